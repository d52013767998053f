"""FrankaKitchen (D4RL's kitchen-partial and kitchen-mixed) on Minari's human demonstrations."""
