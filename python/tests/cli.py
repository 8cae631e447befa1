"""What the tests compare the module with: the `ironfit` binary of the same build, run as a
subprocess on the same files (IRONFIT_BINARY, IRONFIT_SOURCE_DIR: python/CMakeLists.txt)."""

import json
import os
import subprocess

BINARY = os.environ["IRONFIT_BINARY"]
SOURCE_DIR = os.environ["IRONFIT_SOURCE_DIR"]


def dataset(*parts):
    """The path of a bundled recording (datasets/README.md)."""
    return os.path.join(SOURCE_DIR, "datasets", *parts)


def run(*arguments, env=None):
    """`ironfit ARGUMENTS...`: the finished process, its output as text."""
    return subprocess.run([BINARY, *arguments], capture_output=True, text=True, env=env,
                          check=False)


def fit_json(path, flags):
    """`ironfit fit FLAGS --json=- PATH`: (the calibration file parsed, its text, exit status)."""
    done = run("fit", *flags, "--json=-", path)
    if done.returncode not in (0, 3, 4):
        raise AssertionError(f"ironfit fit exited {done.returncode}: {done.stderr}")
    return json.loads(done.stdout), done.stdout, done.returncode


def message(done):
    """The message `ironfit` printed after "ironfit: " on its last line of stderr."""
    last = done.stderr.rstrip("\n").split("\n")[-1]
    prefix = "ironfit: "
    if not last.startswith(prefix):
        raise AssertionError(f"no message on stderr: {done.stderr!r}")
    return last[len(prefix):]


def write_two_imus(path):
    """wwr-magcal's rows as IMU "a", interleaved with IMU "b": the same rows with the axes turned
    (y, z, x) and offset, a second compass on another sphere centre."""
    with open(dataset("wwr-magcal", "samples.csv"), encoding="utf-8") as source:
        rows = [line.strip().split(",") for line in source.readlines()[1:]]
    with open(path, "w", encoding="utf-8") as out:
        out.write("imu,x,y,z\n")
        for x, y, z in rows:
            out.write(f"a,{x},{y},{z}\n")
            out.write(f"b,{int(y) + 40},{z},{int(x) - 25}\n")
