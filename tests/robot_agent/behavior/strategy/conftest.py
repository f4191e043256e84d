"""Makes `strategy_helpers` importable for the strategy's situation tests."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
