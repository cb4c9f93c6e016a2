"""The fuzzing suite's report: how many generated cases of each kind were tried, and what
they found (printed at the end of any session that ran ``test_fuzz_files.py``)."""

from __future__ import annotations

try:  # tests/robustness as a package, or as a plain folder
    from . import strategies
except ImportError:
    import strategies


def pytest_terminal_summary(terminalreporter):
    stats = strategies.STATS
    if not stats:
        return
    write = terminalreporter.write_line
    terminalreporter.section("hugsim fuzzing: generated cases")
    for kind in strategies.KINDS:
        s = stats.get(kind)
        if s is None:
            continue
        codes = ", ".join(f"{k}: {v}" for k, v in sorted(s["exit_codes"].items()))
        write(f"{kind:<9} {s['tried']:>5} cases in {s['seconds']:6.1f} s  (commands' exit codes "
              f"{codes}; "
              f"{len(s['findings'])} distinct failure(s), {len(s['timeouts'])} timeout(s), "
              f"skipped: {s['skipped_slow']} of a slow class, {s['skipped_duplicate']} "
              f"duplicates, {s['skipped_budget']} over the time budget)")
        for line in s["timeouts"][:5]:
            write(f"          timeout: {line[:160]}")
        notes = sorted(s["notes"].items(), key=lambda item: -item[1]["count"])
        for what, note in notes[:5]:
            write(f"          note: {what} ({note['count']} case(s))")
