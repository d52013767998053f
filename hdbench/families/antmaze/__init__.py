"""AntMaze (D4RL's antmaze U-Maze / Medium / Large on gymnasium-robotics AntMaze-v5): the
goal-reaching ant SAC, its waypoint-driven datasets and closed-loop evaluation."""
