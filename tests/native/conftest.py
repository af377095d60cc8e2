"""Shared test modules of tests/ (real_data) importable from the native tests."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
