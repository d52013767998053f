# The mazes hdbench ships: D4RL's maze2d U-Maze, Medium and Large (gymnasium-robotics PointMaze
# v3 maps), their evaluation goal cell and episode length, D4RL maze2d-v1's published reference
# returns and the dataset size per tier. The format is the one a user maps file uses
# (hdbench/families/maze/maps.py has the full description; HDBENCH_MAZES names user files).
#
#   grid       one string per row, `#` wall, `.` free; the outer ring must be walls
#   goals      Maze2D's evaluation goal cells, [row, col] (row 0 is the top row)
#   starts     optional start cells; left out: every free cell (the env's own draw, as D4RL's)
#   max_steps  episode length
#   d4rl_ref   optional [min, max] returns for D4RL's 0.5-radius reward; left out: the
#              D4RL-scale score is NaN and hdbench's own scale (score_own) is the one to read
#
# Changing an entry here changes the data and results of every committed run on that maze.
mazes:
  umaze:
    title: U-Maze
    env_id: PointMaze_UMaze-v3
    max_steps: 300
    goals: [[1, 1]]
    d4rl_ref: [23.85, 161.86]
    dataset_steps: {paper: 1000000, cpu: 1000000, smoke: 20000}
    grid:
      - "#####"
      - "#...#"
      - "###.#"
      - "#...#"
      - "#####"

  medium:
    title: Medium
    env_id: PointMaze_Medium-v3
    max_steps: 600
    goals: [[6, 6]]
    d4rl_ref: [13.13, 277.39]
    dataset_steps: {paper: 2000000, cpu: 2000000, smoke: 20000}
    grid:
      - "########"
      - "#..##..#"
      - "#..#...#"
      - "##...###"
      - "#..#...#"
      - "#.#..#.#"
      - "#...#..#"
      - "########"

  large:
    title: Large
    env_id: PointMaze_Large-v3
    max_steps: 800
    goals: [[7, 9]]
    d4rl_ref: [6.7, 273.99]
    dataset_steps: {paper: 4000000, cpu: 4000000, smoke: 20000}
    grid:
      - "############"
      - "#....#.....#"
      - "#.##.#.#.#.#"
      - "#......#...#"
      - "#.####.###.#"
      - "#..#.#.....#"
      - "##.#.#.#.###"
      - "#..#...#...#"
      - "############"
