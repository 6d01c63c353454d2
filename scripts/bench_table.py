"""Print the medians criterion measured (target/criterion/**/new/estimates.json) as a table:
`make bench` runs the benchmarks, then this. `make report` reads them through `medians`."""

import json
import pathlib
import sys


def medians(root: pathlib.Path, since: float = 0.0) -> list[tuple[str, float, float, float]]:
    """(benchmark, median ms, 95% CI low, high) of each benchmark under `root` measured after
    `since` (a time.time())."""
    rows = []
    for estimates in sorted(root.glob("**/new/estimates.json")):
        if estimates.stat().st_mtime < since:
            continue
        median = json.loads(estimates.read_text())["median"]
        name = "/".join(estimates.parent.parent.relative_to(root).parts)
        ci = median["confidence_interval"]
        rows.append((name, median["point_estimate"] / 1e6, ci["lower_bound"] / 1e6, ci["upper_bound"] / 1e6))
    return rows


if __name__ == "__main__":
    rows = medians(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion"))
    width = max((len(r[0]) for r in rows), default=10)
    print(f"{'benchmark':<{width}}  {'median ms':>10}  {'95% CI':>17}")
    for name, point, lo, hi in rows:
        print(f"{name:<{width}}  {point:>10.3f}  [{lo:>7.3f}, {hi:>7.3f}]")
