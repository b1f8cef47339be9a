"""OpenSim 4.6's InverseKinematicsSolver on the problem `cargo bench -p stance-synth --bench ik`
times: tests/reference/fixtures/opensim_ik/problem.json, the model built as
tests/reference/opensim_ik.py builds it, every frame tracked (accuracy 1e-10, warm-started).
Prints the median over 5 runs of the tracking loop (the model's construction and
initSystem excluded). Run from the repository root:

    python3 stages/synth/benches/ik_opensim.py

Needs opensim==4.6 (tests/reference/requirements.txt).
"""
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "tests" / "reference"))
import opensim_ik  # noqa: E402


def main():
    runs = []
    frames = 0
    problem = opensim_ik.load()
    for _ in range(5):
        prepared = opensim_ik.prepare(problem)
        t0 = time.perf_counter()
        frames = len(opensim_ik.track(prepared, record=False))
        runs.append(time.perf_counter() - t0)
    median = statistics.median(runs)
    print(f"OpenSim {opensim_ik.osim.GetVersion()} InverseKinematicsSolver: median {median * 1e3:.2f} ms per trial of "
          f"{frames} frames, {median * 1e6 / frames:.0f} us per frame (5 runs; tracking only)")


if __name__ == "__main__":
    main()
