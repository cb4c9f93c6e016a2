"""Benchmark: the same benchmark script run on several commits of hugsim, in one sitting.

Run by hand (not part of the test suite), from a clone with the commits in its history:

    python benchmarks/bench_commits.py cba2553 HEAD [--rounds 3] [--repeat 7]
    python benchmarks/bench_commits.py --bisect cba2553 HEAD     # find where time went

Each commit is checked out into its own work tree (``git worktree`` under
``--trees``, default ``$TMPDIR/hugsim-commits``) and imported from there (its ``src`` on
``PYTHONPATH``) under this environment's numpy, scipy and numba, so that only hugsim's own
code differs between the rows; its kernels compile into its own tree's cache before the
timed rounds. The rounds alternate between the commits (A B A B ...), so that a change in
the machine's load falls on all of them alike. The benchmark is this tree's script
(``--script``, default ``benchmarks/bench_simulate.py``), the same for every commit; its
lines ``(c) ...`` and ``(d) ...`` (the compiled 6-DOF and longitudinal runs) are read.

Output: per commit the median over rounds of each line's median time, and its ratio
against the first commit's (the baseline). ``--bisect OLD NEW`` times OLD and NEW, then
halves the first-parent history between them towards the slower half until one commit
remains, and prints every commit it timed.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
LINE = re.compile(r"^\((c|d)\) .*?\s(\d+\.\d+)\s+\d")


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(REPO), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def tree(commit: str, trees: Path) -> Path:
    """The work tree of ``commit`` (made on first use)."""
    sha = _git("rev-parse", "--short=10", commit)
    path = trees / sha
    if not (path / "src" / "hugsim").is_dir():
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-f",
                        str(path), sha], check=True, capture_output=True)
    return path


def run_once(src_tree: Path, script: Path, repeat: int) -> dict[str, float]:
    """The benchmark's (c) and (d) medians [s] with hugsim imported from ``src_tree``."""
    env = {**os.environ, "PYTHONPATH": str(src_tree / "src")}
    env.pop("NUMBA_CACHE_DIR", None)  # each tree's kernels in its own cache
    out = subprocess.run([sys.executable, str(script), "--repeat", str(repeat)], env=env,
                         cwd=src_tree, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{src_tree.name}: the benchmark failed:\n{out.stderr[-2000:]}")
    found = {m.group(1): float(m.group(2)) for line in out.stdout.splitlines()
             if (m := LINE.match(line))}
    if set(found) != {"c", "d"}:
        raise RuntimeError(f"{src_tree.name}: no (c)/(d) lines in:\n{out.stdout}")
    return found


def measure(commits: list[str], trees: Path, script: Path, rounds: int,
            repeat: int) -> dict[str, dict[str, float]]:
    paths = {c: tree(c, trees) for c in commits}
    for c in commits:  # compile (or load) each commit's kernels outside the timed rounds
        run_once(paths[c], script, 1)
    times: dict[str, dict[str, list[float]]] = {c: {"c": [], "d": []} for c in commits}
    for _ in range(rounds):
        for c in commits:
            for key, value in run_once(paths[c], script, repeat).items():
                times[c][key].append(value)
    return {c: {k: statistics.median(v) for k, v in t.items()} for c, t in times.items()}


def table(result: dict[str, dict[str, float]], baseline: str) -> str:
    base = result[baseline]
    lines = [f"{'commit':<12} {'6-DOF [ms]':>10} {'ratio':>6} {'long. [ms]':>10} {'ratio':>6}"
             "  subject"]
    for c, t in result.items():
        subject = _git("log", "-1", "--format=%s", c)[:60]
        lines.append(f"{_git('rev-parse', '--short=10', c):<12} {t['c'] * 1e3:10.2f} "
                     f"{t['c'] / base['c']:6.2f} {t['d'] * 1e3:10.2f} "
                     f"{t['d'] / base['d']:6.2f}  {subject}")
    return "\n".join(lines)


def bisect(old: str, new: str, trees: Path, script: Path, rounds: int,
           repeat: int) -> dict[str, dict[str, float]]:
    """Halve the first-parent history from ``old`` to ``new`` towards the slower side."""
    history = [old] + _git("rev-list", "--first-parent", "--reverse",
                           f"{old}..{new}").split()
    timed = measure([history[0], history[-1]], trees, script, rounds, repeat)
    lo, hi = 0, len(history) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        timed.update(measure([history[lo], history[mid], history[hi]], trees, script,
                             rounds, repeat))
        t_lo, t_mid, t_hi = (timed[history[k]]["c"] for k in (lo, mid, hi))
        if t_mid - t_lo >= t_hi - t_mid:  # most of the time went before mid
            hi = mid
        else:
            lo = mid
        print(f"... between {history[lo][:10]} and {history[hi][:10]}", file=sys.stderr)
    return dict(sorted(timed.items(), key=lambda item: history.index(item[0])))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("commits", nargs="+", help="commits to time; the first is the baseline")
    ap.add_argument("--bisect", action="store_true",
                    help="find the commit between the two given where the time went")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds")
    ap.add_argument("--repeat", type=int, default=7, help="runs per benchmark call")
    ap.add_argument("--script", type=Path, default=REPO / "benchmarks" / "bench_simulate.py")
    ap.add_argument("--trees", type=Path,
                    default=Path(tempfile.gettempdir()) / "hugsim-commits")
    args = ap.parse_args()
    args.trees.mkdir(parents=True, exist_ok=True)
    script = args.script.resolve()
    if args.bisect:
        if len(args.commits) != 2:
            ap.error("--bisect takes two commits: OLD NEW")
        result = bisect(*args.commits, args.trees, script, args.rounds, args.repeat)
    else:
        result = measure(args.commits, args.trees, script, args.rounds, args.repeat)
    print(f"{args.script.name}, medians over {args.rounds} alternating rounds of "
          f"--repeat {args.repeat}; ratios against the first commit")
    print(table(result, next(iter(result))))


if __name__ == "__main__":
    main()
