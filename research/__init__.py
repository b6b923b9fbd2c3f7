"""Studies and experiments behind docs/RESULTS.md: not the product, not in any wheel. Each runs one way,
from the repository root: `.venv/bin/python -m research.NAME --help` (research/README.md lists them)."""
