"""Wall time of the first-screen demo (`gaitsim demo`: replay of the shipped walk + HTML + PDF report).

python benchmarks/bench_demo.py   -> prints seconds per run (3 runs; the machine is shared: quote the best)
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from typer.testing import CliRunner

from gaitsim_cli.app import app


def main() -> None:
    runner = CliRunner()
    times = []
    for k in range(3):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            result = runner.invoke(app, ["demo", "-o", str(Path(tmp) / f"demo{k}")])
            times.append(time.perf_counter() - t0)
            if result.exit_code != 0:
                raise SystemExit(result.output)
    print(f"gaitsim demo: {', '.join(f'{t:.1f}' for t in times)} s (best {min(times):.1f} s)")


if __name__ == "__main__":
    main()
