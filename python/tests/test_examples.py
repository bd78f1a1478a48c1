"""The Python examples run and say what they did."""
import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


def run(*args):
    return subprocess.run([sys.executable, *map(str, args)], check=True, capture_output=True,
                          text=True).stdout


def test_ur5e_energy_plots_the_route(tmp_path):
    png = tmp_path / "energy.png"
    out = run(EXAMPLES / "ur5e_energy.py", "--out", png)
    assert "rest to rest" in out and "% less" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # It never overwrites without --force.
    again = subprocess.run([sys.executable, str(EXAMPLES / "ur5e_energy.py"), "--out", str(png)],
                           capture_output=True, text=True)
    assert again.returncode != 0 and "exists" in again.stderr


def test_replan_obstacle_switches_without_stopping():
    out = run(EXAMPLES / "replan_obstacle.py")
    assert "replanned at t =" in out and "new motion:" in out
