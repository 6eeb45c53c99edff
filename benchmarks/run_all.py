"""Run every ``benchmarks/bench_*.py`` in turn and print their tables (``make bench``).

Each benchmark is a flat script that measures ratios side by side in one process; copy the figures into
``benchmarks/RESULTS.md`` with the command and the machine they came from (the tuning history is in
``benchmarks/HISTORY.md``). The planner-quality tables come from ``prednbv benchmark`` (RESULTS.md says how), not
from here.
"""

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent


def main() -> int:
    failed = []
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"\n## {script.stem}\n", flush=True)
        if subprocess.run([sys.executable, str(script)]).returncode != 0:
            failed.append(script.name)
    if failed:
        print(f"\nfailed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
