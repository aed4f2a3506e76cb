import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", deadline=None, max_examples=120, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else "default")

from tests import tie_log  # noqa: E402


def pytest_terminal_summary(terminalreporter):
    """Report how many (point, luxel) pairs the exactness tests compared and how many were ties."""
    if not tie_log.ROWS:
        return
    terminalreporter.section("light buffer vs reference: ties")
    total = [0, 0, 0]
    for name, (compared, disagree, ties) in sorted(tie_log.ROWS.items()):
        terminalreporter.write_line(f"{name:<48} {compared:>12,} pairs {disagree:>6} disagree {ties:>6} ties")
        total = [a + b for a, b in zip(total, (compared, disagree, ties))]
    terminalreporter.write_line(f"{'total':<48} {total[0]:>12,} pairs {total[1]:>6} disagree {total[2]:>6} ties")
