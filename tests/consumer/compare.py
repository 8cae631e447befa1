"""Compares what the consumer program (tests/consumer/consumer.cc) wrote and printed with the
calibration file `ironfit fit --json` wrote for the same recording and options: the two files
must be the same document, and every printed number must be the file's, bit for bit (%.17g
round-trips a double). Used by tests/install_test.sh.

    compare.py CLI_JSON LIBRARY_JSON NUMBERS
"""
import json
import sys


def numbers_by_imu(path):
    """{imu: {key: [floats] or str}} from the consumer's "key value..." lines."""
    imus, current = {}, None
    with open(path, encoding="utf-8") as lines:
        for line in lines:
            if line.startswith("imu "):  # The name is the rest of the line: it may hold spaces.
                current = imus.setdefault(line[4:].rstrip("\n"), {})
                continue
            key, *values = line.split()
            if current is not None:
                current[key] = values
    return imus


def flat(value):
    if isinstance(value, list):
        return [x for item in value for x in flat(item)]
    return [value]


def main(cli_path, library_path, numbers_path):
    with open(cli_path, encoding="utf-8") as f:
        cli = json.load(f)
    with open(library_path, encoding="utf-8") as f:
        library = json.load(f)
    problems = []
    if cli != library:
        problems.append("the calibration files differ")
    printed = numbers_by_imu(numbers_path)
    for entry in cli["imus"]:
        got = printed.get(entry["imu"])
        if got is None:
            problems.append(f"IMU {entry['imu']}: not printed")
            continue
        fit = entry.get("fit")
        expected = {"verdict": [entry.get("verdict", "")] if entry.get("verdict") else []}
        if "minmax" in entry:
            expected["minmax_offset_ut"] = entry["minmax"]["offset_ut"]
        if fit is not None:
            for key in ("offset_ut", "soft_iron", "radius_ut", "offset_stddev_ut",
                        "soft_iron_stddev", "radius_stddev_ut"):
                expected[key] = flat(fit[key])
            expected["rms_ut"] = [fit["residuals"]["rms_ut"]]
            expected["coverage"] = [entry["coverage"]["fraction"]]
        elif got.get("fit_ok") != ["0"]:
            problems.append(f"IMU {entry['imu']}: the file has no fit, the library says fit_ok")
        for key, values in expected.items():
            values = flat(values)
            shown = got.get(key, [])
            if key == "verdict":
                if shown != [str(v) for v in values]:
                    problems.append(f"IMU {entry['imu']} {key}: {shown} != {values}")
            elif [float(x) for x in shown] != [float(x) for x in values]:
                problems.append(f"IMU {entry['imu']} {key}: {shown} != {values}")
    for problem in problems:
        print("compare:", problem, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
