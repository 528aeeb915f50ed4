"""Mutation testing of the core with mutmut 3: how many planted bugs do the tests catch?

Each group below names source files and the tests that exercise them (files, or ``file::test`` node
ids to leave a file's slow scenario runs out).  mutmut's first pass records which of those tests
call each function; a mutant then runs only the tests of its function, fastest first, and stops at
the first failure.  For each group the
driver exports the last commit (``git archive HEAD``; ``--tree`` copies the working tree
instead) into a scratch folder, runs ``mutmut run`` there with one process (the repository's
own files are never mutated) with one process per core (``--jobs``), and prints per group: mutants, killed, survived (with "no tests":
no selected test calls the function), the score, and every surviving mutant that is not an
accepted equivalent in ``mutation/equivalents.txt``.  Exit status 1 if any such survivor is
left, so a new one stands out.

    python scripts/mutation.py                     # every group (about an hour on two idle cores)
    python scripts/mutation.py geometry rng        # some groups
    python scripts/mutation.py --again kalman      # after new tests: rerun only the survivors (and
                                                   # what an interrupted run left unchecked)
    python scripts/mutation.py --check kalman      # after new tests: run just the unexplained survivors
                                                   # of the last run against them, one by one
    python scripts/mutation.py --list              # the groups and their files

mutmut cannot mutate decorated functions (the Numba kernels, properties, class methods): those
are covered by the kernels' own tests against NumPy references, not by this score.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EQUIVALENTS = ROOT / "mutation" / "equivalents.txt"
SENTINEL = ".wmr-sense-mutation"          # marks a scratch folder this script made (and may delete)
DATA_DIRS = ["tests", "robots", "sensors", "worlds", "scenarios", "estimators", "docs", "benchmarks"]   # docs: tests run its examples; benchmarks: the sonar sampling test reuses its study
# error messages and type names are checked by the CLI and config tests, not by these groups
DISABLED = ["string.lower", "string.upper", "string.wrap", "string.method.swap"]

S, E, T = "wmr_sense/sensors/", "wmr_sense/estimators/", "tests/"
GROUPS: dict[str, tuple[list[str], list[str]]] = {
    "geometry": (["wmr_sense/geometry.py"],
                 [T + "test_core.py", T + "test_geometry.py"]),
    "rng": (["wmr_sense/rng.py"], [T + "test_core.py", T + "test_noise_streams.py"]),
    "noise": ([S + "noise.py"], [T + "test_noise.py", T + "test_noise_truths.py"]),
    "encoders": ([S + "encoders.py"], [T + "test_encoders.py", T + "test_encoder_truths.py", T + "test_boundaries.py"]),
    "proprioceptive": ([S + f for f in ("odometry.py", "gyro.py", "compass.py")],
                       [T + f for f in ("test_odometry.py", "test_kinematics_truths.py", "test_gyro.py", "test_compass.py",
                                        "test_compass_truths.py", "test_gyro_truths.py",
                                        "test_measurement_contract.py", "test_boundaries.py")]),
    # the pose update shared by the odometry sensor and the filters
    "kinematics": (["wmr_sense/kinematics.py"], [T + "test_kinematics_truths.py", T + "test_odometry.py"]),
    "gps": ([S + "gps.py", S + "constellation.py"],
            [T + "test_gps.py", T + "test_gps_truths.py", T + "test_measurement_contract.py"]),
    "range": ([S + f for f in ("sonar.py", "sonar_array.py", "range_model.py", "laser.py", "ir.py", "ranging.py",
                               "beacons.py", "landmarks.py")],
              [T + f for f in ("test_sonar.py", "test_sonar_kernels.py", "test_sonar_sampling.py", "test_range_models.py",
                               "test_range_kernels.py", "test_laser.py", "test_ir.py", "test_beacons.py",
                               "test_landmarks.py", "test_boundaries.py", "test_sonar_later_pings.py",
                               "test_sonar_robot_crosstalk.py", "test_range_truths.py", "test_laser_truths.py",
                               "test_ir_truths.py", "test_beacon_truths.py", "test_sonar_truths.py",
                               "test_sonar_array_truths.py")]),
    # the camera models; sensor.py, bearings.py, render.py and frames.py (the camera as a sensor and
    # its recorded frames) are left to the sensor and scenario tests, kernels.py is Numba (not mutated)
    "cameras": ([S + "cameras/" + f for f in ("pinhole.py", "hyperbolic.py", "parabolic.py", "unified.py", "spherical.py",
                                              "design.py", "mirror_trace.py", "unwarp.py", "omni.py")],
                [T + f for f in ("test_omni_truths.py", "test_pinhole_truths.py", "test_cameras_truths.py", "test_cameras_models.py", "test_cameras_unwarp.py",
                                 "test_vision_jacobians.py", "test_boundaries.py")]),
    "sensor-base": ([S + "base.py", S + "loader.py"],
                    [T + f for f in ("test_sensor_base_truths.py", "test_measurement_contract.py", "test_sensor_files.py",
                                     "test_sensor_frames.py", "test_sensors_in_loop.py",
                                     "test_scan_rows_truths.py")]),
    "kalman": ([E + f for f in ("kalman.py", "ekf.py", "ukf.py", "gating.py")],
               [T + f for f in ("test_kalman.py", "test_kalman_general.py", "test_ukf_core.py", "test_ekf_ukf.py", "test_filter_numerics.py", "test_boundaries.py",
                                "test_example_12_5.py",
                                # the information form of many-row readings and their row-wise gate
                                "test_estimation_clutter.py", "test_beam_gating.py",
                                "test_ekf_information_truths.py", "test_gating_rows_truths.py")]),
    "localization": ([E + f for f in ("localization.py", "fusion.py", "models.py", "motion.py")],
                     [T + f for f in ("test_ekf_ukf.py", "test_fusion.py", "test_filter_numerics.py",
                                      "test_estimation_scenarios.py", "test_localization_wheel_slip.py",
                                      "test_beam_gating.py", "test_localization_belief.py",
                                      "test_fusion_truths.py", "test_localization_truths.py",
                                      "test_unread_sensors.py", "test_repeatable_runs.py", "test_scan_rows_truths.py")]
                     # the gyro-error states' parts (the file's turning runs take seconds each)
                     + [T + "test_gyro_bias.py::" + t for t in (
                         "test_augmented_motion_jacobians_match_central_differences",
                         "test_augmented_motion_corrects_the_measured_integral", "test_padded_motion_moves_the_pose_only",
                         "test_the_prior_comes_from_the_gyro_spec", "test_gyro_states_refusals",
                         "test_gyro_assumed_overrides_the_spec_the_prior_comes_from",
                         "test_at_rest_the_bias_estimate_is_the_batch_least_squares")]),
    "particle": ([E + "particle.py"], [T + "test_particle.py", T + "test_particle_truths.py", T + "test_repeatable_runs.py",
                                     T + "test_scan_rows_truths.py"]),
    "slam": ([E + "slam.py", E + "trilateration.py"],
             [T + f for f in ("test_slam.py", "test_slam_truths.py", "test_trilateration.py",
                              "test_trilateration_truths.py", "test_repeatable_runs.py")]),
    "estimator-misc": ([E + f for f in ("metrics.py", "truth.py", "dead_reckoning.py", "base.py", "example_12_5.py")],
                       [T + f for f in ("test_metrics.py", "test_metrics_rules.py", "test_odometry.py",
                                        "test_example_12_5.py", "test_estimator_misc_truths.py",
                                        "test_unread_sensors.py", "test_repeatable_runs.py", "test_dead_reckoning_truths.py")]),
    "loop": (["wmr_sense/sim/loop.py", "wmr_sense/sim/readers.py"],
             [T + f for f in ("test_loop.py", "test_loop_casts.py", "test_noise_streams.py",
                              "test_wheel_angles_dynamic.py", "test_sensors_in_loop.py",
                              # several robots, moving bodies, sonar readings waiting for pings
                              "test_multi_robot.py", "test_moving_bodies.py",
                              "test_laser_moving_bodies.py", "test_sonar_later_pings.py", "test_loop_truths.py", "test_loop_setup_truths.py", "test_loop_tick_truths.py",
                              "test_unread_sensors.py", "test_repeatable_runs.py")]
             # stepping (the file's docstring test reads mutmut's trampolines as undocumented names)
             + [T + "test_api.py::" + t for t in ("test_stepped_run_matches_the_stored_hash",
                                                  "test_stepped_run_equals_a_plain_run",
                                                  "test_state_between_steps_and_the_end")]),
    "lyapunov": (["wmr_sense/control/lyapunov.py"], [T + "test_controllers_lyapunov.py", T + "test_lyapunov_rate.py"]),
}
# slow tests a group's files hold that add nothing the group's fast tests lack (per mutant, mutmut
# runs every selected test that calls the mutated function until one fails)
DESELECT: dict[str, list[str]] = {
    "sensor-base": [T + "test_sensor_files.py::test_gps_map_writes_a_png_and_reports_availability"],
    # a 10 s run that reaches every function of the filter; tests/test_particle_truths.py checks the
    # parts it exercises (uniform prior, likelihood field, injection) one by one
    "particle": [T + "test_particle.py::test_global_localization_in_the_office_from_a_uniform_prior"],
}
KILLED = {"killed", "timeout", "caught by type check", "segfault"}
# a mutant whose tests run this many times longer than the clean run (plus 1 s) is a timeout
# (killed): mutmut's default 15 spent most of a group's time waiting on mutants that loop forever
TIMEOUT_MULTIPLIER = 4.0


def load_equivalents(path: Path = EQUIVALENTS) -> dict[str, str]:
    """``mutant name  # reason`` per line ('#' lines and blank lines skipped); a reason is required."""
    out = {}
    if not path.exists():
        return out
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        name, sep, reason = line.partition("#")
        if not sep or not reason.strip():
            raise SystemExit(f"error: {path.name}:{n}: an equivalent mutant needs '# reason'")
        out[name.strip()] = reason.strip()
    return out


def export(dest: Path, tree: bool) -> None:
    """The last commit (or, with ``tree``, the working tree's tracked and unignored files) into ``dest``."""
    dest.mkdir(parents=True)
    (dest / SENTINEL).write_text("scratch copy for scripts/mutation.py\n")
    if not tree:
        archive = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
        return
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def configure(dest: Path, sources: list[str], tests: list[str], deselect: list[str] = ()) -> list[str]:
    """Append the group's [tool.mutmut] table to the copy's pyproject.toml; returns the tests kept."""
    kept = [t for t in tests if (dest / t.split("::")[0]).is_file()]     # a file or a file::test node id
    if not kept:
        raise SystemExit(f"error: none of the group's test files exist: {tests}")
    q = lambda xs: "[" + ", ".join(json.dumps(x) for x in xs) + "]"   # noqa: E731
    with open(dest / "pyproject.toml", "a") as fh:
        fh.write("\n[tool.mutmut]\n"
                 f'source_paths = ["wmr_sense"]\nonly_mutate = {q(sources)}\n'
                 f"pytest_add_cli_args_test_selection = {q(kept)}\n"
                 f"also_copy = {q([d for d in DATA_DIRS if (dest / d).exists()])}\n"
                 f"disable_mutation_types = {q(DISABLED)}\n"
                 f"timeout_multiplier = {TIMEOUT_MULTIPLIER}\n"
                 f"pytest_add_cli_args = {q([a for d in deselect for a in ('--deselect', d)])}\n")
    return kept


def results(dest: Path) -> dict[str, str]:
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=dest,
                         capture_output=True, text=True).stdout
    return dict(m.groups() for m in re.finditer(r"^\s+(\S+): (.+?)\s*$", out, re.M))


def refresh_tests(dest: Path, tree: bool, sources: list[str], tests: list[str], deselect: list[str] = ()) -> list[str]:
    """Bring a finished group's copy up to date with the current tests (and test selection)."""
    fresh = dest.parent / f".{dest.name}-fresh"
    if fresh.exists():
        shutil.rmtree(fresh)
    export(fresh, tree)
    for d in (dest, dest / "mutants"):
        shutil.rmtree(d / "tests")
        shutil.copytree(fresh / "tests", d / "tests")
        shutil.copy2(fresh / "pyproject.toml", d / "pyproject.toml")
    shutil.rmtree(fresh)
    kept = configure(dest, sources, tests, deselect)
    shutil.copy2(dest / "pyproject.toml", dest / "mutants" / "pyproject.toml")
    return kept


def _children_cpu() -> float:
    """CPU seconds (user + system) of every finished child process and their children: mutmut's
    work, whatever else the machine runs (wall time on a shared host is not the group's cost)."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_group(name: str, work: Path, tree: bool, equivalents: dict[str, str], again: bool = False,
              jobs: int = 1) -> dict:
    sources, tests = GROUPS[name]
    dest = work / name
    if dest.exists() and not (dest / SENTINEL).exists():
        raise SystemExit(f"error: {dest} exists and was not made by this script; choose another --work")
    names: list[str] = []
    if again and (dest / "mutants").is_dir():
        names = [m for m, s in results(dest).items() if s in ("survived", "no tests", "not checked", "skipped")]
        kept = refresh_tests(dest, tree, sources, tests, DESELECT.get(name, []))
    else:
        if dest.exists():
            shutil.rmtree(dest)
        export(dest, tree)
        kept = configure(dest, sources, tests, DESELECT.get(name, []))
    t0, cpu0 = time.time(), _children_cpu()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    with open(dest / "mutmut.log", "a" if names else "w") as log:
        rc = subprocess.run(["nice", "-n", "15", sys.executable, "-m", "mutmut", "run", "--max-children", str(jobs),
                             *names], cwd=dest, env=env, stdout=log, stderr=subprocess.STDOUT).returncode
    status = results(dest)
    if not status:
        raise SystemExit(f"error: mutmut gave no results for {name} (exit {rc}); see {dest / 'mutmut.log'}")
    minutes, cpu_minutes = (time.time() - t0) / 60, (_children_cpu() - cpu0) / 60
    killed = sum(s in KILLED for s in status.values())
    unrun = sum(s in ("skipped", "not checked") for s in status.values())     # an interrupted run
    survivors = sorted(m for m, s in status.items() if s not in KILLED and s not in ("skipped", "not checked"))
    equivalent = [m for m in survivors if m in equivalents]
    new = [m for m in survivors if m not in equivalents]
    tested = len(status) - unrun
    if not tested:
        raise SystemExit(f"error: mutmut tested no mutant of {name} (exit {rc}); see {dest / 'mutmut.log'}")
    score = 100.0 * (killed + len(equivalent)) / tested if tested else 0.0
    return {"group": name, "rc": rc, "minutes": round(minutes, 1), "cpu_minutes": round(cpu_minutes, 1), "mutants": tested, "not_run": unrun, "killed": killed,
            "equivalent": len(equivalent), "survivors": {m: status[m] for m in new}, "score": round(score, 1),
            "tests": kept, "log": str(dest / "mutmut.log")}


def check_survivors(name: str, work: Path, tree: bool, equivalents: dict[str, str], only=()) -> dict:
    """Run each unexplained survivor of a group's last run against the current tests: the copy's
    tests are refreshed and every survivor is switched on by mutmut's ``MUTANT_UNDER_TEST`` in turn,
    with the group's tests run until the first failure.  A quick check after writing tests for
    survivors (mutmut's own rerun, ``--again``, redoes every mutant whose tests changed); the
    verdicts are printed, not stored in mutmut's results."""
    sources, tests = GROUPS[name]
    dest = work / name
    if not (dest / "mutants").is_dir():
        raise SystemExit(f"error: {dest} has no mutmut run to check; run the group first")
    status = results(dest)
    survivors = sorted(m for m, st in status.items() if st not in KILLED and m not in equivalents
                       and (not only or m in only))
    kept = refresh_tests(dest, tree, sources, tests, DESELECT.get(name, []))
    deselect = [a for d in DESELECT.get(name, []) for a in ("--deselect", d)]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    t0, left = time.time(), {}
    for m in survivors:
        rc = subprocess.run(["nice", "-n", "15", sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                             "-p", "no:randomly", *deselect, *kept], cwd=dest / "mutants",
                            env={**env, "MUTANT_UNDER_TEST": m}, capture_output=True).returncode
        if rc == 0:
            left[m] = "survived"
    return {"group": name, "checked": len(survivors), "survivors": left, "minutes": round((time.time() - t0) / 60, 1)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("groups", nargs="*", help=f"groups to run (default all): {', '.join(GROUPS)}")
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "wmr-sense-mutation",
                    help="scratch folder for the copies (default: %(default)s)")
    ap.add_argument("--tree", action="store_true", help="mutate the working tree's files, not the last commit")
    ap.add_argument("--again", action="store_true",
                    help="reuse a group's earlier copy: refresh its tests and rerun only its survivors "
                         "(and the mutants an interrupted run left unchecked)")
    ap.add_argument("--check", action="store_true",
                    help="run only the unexplained survivors of each group's last run against the current "
                         "tests, one by one (a quick check; the verdicts are not stored)")
    ap.add_argument("--mutants", nargs="+", default=(), metavar="NAME",
                    help="with --check: only these survivors (names as mutmut prints them)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="mutants tested at once (default: one per core, %(default)s here)")
    ap.add_argument("--list", action="store_true", help="print the groups and exit")
    args = ap.parse_args(argv)
    if args.list:
        for g, (src, tests) in GROUPS.items():
            print(f"{g:16s} {' '.join(src)}\n{'':16s} tests: {' '.join(tests)}")
        return 0
    unknown = [g for g in args.groups if g not in GROUPS]
    if unknown:
        print(f"error: unknown group(s) {', '.join(unknown)}; choose from {', '.join(GROUPS)}", file=sys.stderr)
        return 2
    equivalents = load_equivalents()
    if args.check:
        left = 0
        for g in args.groups or list(GROUPS):
            r = check_survivors(g, args.work, args.tree, equivalents, set(args.mutants))
            left += len(r["survivors"])
            print(f"{g:16s} {r['checked']:4d} survivors checked, {len(r['survivors'])} still alive ({r['minutes']} min)")
            for m in r["survivors"]:
                print(f"    {m}")
        return 1 if left else 0
    rows = []
    for g in args.groups or list(GROUPS):
        r = run_group(g, args.work, args.tree, equivalents, args.again, max(1, args.jobs))
        rows.append(r)
        print(f"{g:16s} {r['mutants']:5d} mutants  {r['killed']:5d} killed  {r['equivalent']:3d} equivalent  "
              f"{len(r['survivors']):3d} surviving  score {r['score']:5.1f} %  ({r['minutes']} min, {r['cpu_minutes']} min of CPU)"
              + (f"  [{r['not_run']} not run]" if r["not_run"] else ""), flush=True)
        for m, s in r["survivors"].items():
            print(f"    {m}: {s}   (mutmut show {m}, in {args.work / g})")
    total = sum(r["mutants"] for r in rows)
    good = sum(r["killed"] + r["equivalent"] for r in rows)
    left = sum(len(r["survivors"]) for r in rows)
    minutes = sum(r["minutes"] for r in rows)
    cpu = sum(r["cpu_minutes"] for r in rows)
    print(f"total: {total} mutants, score {100.0 * good / max(total, 1):.1f} %, {left} unexplained survivors "
          f"({minutes:.1f} min, {cpu:.1f} min of CPU: about {cpu / max(args.jobs, 1):.0f} min on {args.jobs} idle cores)")
    (args.work / "summary.json").write_text(json.dumps(rows, indent=1))
    return 1 if left else 0


if __name__ == "__main__":
    sys.exit(main())
