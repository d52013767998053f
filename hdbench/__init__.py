"""hdbench: a benchmark harness for Hierarchical Diffuser (Chen et al., ICLR 2024)."""

__version__ = "0.1.0"
