"""The package's surface: type stubs installed beside the module, enums, and long calls that
release the GIL (another Python thread runs meanwhile)."""
import ast
import pathlib
import re
import threading
import time

import armplan


def test_stubs_name_every_public_class_and_function():
    stub = pathlib.Path(armplan._armplan.__file__).with_name("_armplan.pyi")
    tree = ast.parse(stub.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = set(armplan.__all__) - {"__version__", "pose"}
    assert public <= names, public - names
    assert (stub.parent / "py.typed").exists()


def test_status_codes_are_enums():
    assert armplan.PlanStatus.Found != armplan.PlanStatus.NoPath
    assert {s.name for s in armplan.AttachStatus} >= {"Attached", "InCollision", "Isolated"}


def test_roadmap_build_releases_the_gil(scenario, tmp_path):
    # The PUMA 560 cell with 1000 roadmap nodes: a build of a few hundred milliseconds (the
    # shipped 160 nodes can take less than the 50 ms the check below needs).
    text = pathlib.Path(scenario("puma560_cell")).read_text()
    bigger = re.sub(r"roadmap: \{nodes: [0-9]+,", "roadmap: {nodes: 1000,", text)
    assert bigger != text
    path = tmp_path / "puma560_cell_1000.yaml"
    path.write_text(bigger)
    done = threading.Event()
    built = []

    def build():
        built.append(armplan.Scenario.load(str(path)).motion_planner())
        done.set()

    worker = threading.Thread(target=build)
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    assert built and built[0].num_nodes > 900
    # While the C++ build ran, this thread kept running: about one tick per millisecond.
    assert elapsed > 0.05 and ticks > 0.3 * elapsed / 0.001, (ticks, elapsed)
