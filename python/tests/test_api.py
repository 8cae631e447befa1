"""The rest of the module against the command line: apply() against `ironfit apply`, NumPy input
against the file it came from, the outputs of write() against `ironfit fit`'s, and errors with
the command line's messages."""

import csv
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

import cli
import ironfit

WWR = cli.dataset("wwr-magcal", "samples.csv")
PX4 = cli.dataset("px4-ulog", "sample_logging_tagged_and_default_params.ulg")


def applied_columns(path):
    """The cal_x_ut, cal_y_ut, cal_z_ut text of each row of an `ironfit apply` CSV."""
    with open(path, encoding="utf-8", newline="") as applied:
        return [[row["cal_x_ut"], row["cal_y_ut"], row["cal_z_ut"]]
                for row in csv.DictReader(applied)]


class Api(unittest.TestCase):
    def setUp(self):
        self.temp = tempfile.TemporaryDirectory()
        self.addCleanup(self.temp.cleanup)

    def path(self, name):
        return os.path.join(self.temp.name, name)

    def test_version_is_the_command_lines(self):
        self.assertEqual(cli.run("--version").stdout.split()[1], ironfit.__version__)

    def test_apply_is_ironfit_apply(self):
        result = ironfit.fit(WWR, sensor="ak8963", asa=(176, 178, 165))
        result.write(json=self.path("cal.json"))
        done = cli.run("apply", "--calibration=" + self.path("cal.json"),
                       "--output=" + self.path("applied.csv"), WWR)
        self.assertEqual(done.returncode, 0, done.stderr)
        calibrated = ironfit.apply(result, WWR)
        self.assertEqual(calibrated.shape, (1139, 3))
        # `ironfit apply` writes 6 decimals: the same doubles print the same text.
        self.assertEqual([[f"{value:.6f}" for value in row] for row in calibrated],
                         applied_columns(self.path("applied.csv")))
        # And the samples read, or their values as an array, are the same input.
        samples = ironfit.read_samples(WWR, sensor="ak8963")
        np.testing.assert_array_equal(ironfit.apply(result, samples), calibrated)
        np.testing.assert_array_equal(ironfit.apply(result, samples.values), calibrated)

    def test_apply_of_two_imus_is_ironfit_apply(self):
        # Each IMU's rows get its calibration; the file is read with the fit's imu_column.
        two_imus = self.path("two_imus.csv")
        cli.write_two_imus(two_imus)
        result = ironfit.fit(two_imus, input_scale=0.15, imu_column="imu")
        self.assertEqual(len(result.imus), 2)
        result.write(json=self.path("cal.json"))
        done = cli.run("apply", "--calibration=" + self.path("cal.json"),
                       "--output=" + self.path("applied.csv"), two_imus)
        self.assertIn(done.returncode, (0, 4), done.stderr)
        self.assertEqual([[f"{value:.6f}" for value in row]
                          for row in ironfit.apply(result, two_imus)],
                         applied_columns(self.path("applied.csv")))

    def test_parsed_bytes_are_the_file(self):
        with open(WWR, "rb") as file:
            parsed = ironfit.parse_samples(file.read(), source="memory.csv")
        self.assertEqual(parsed.source, "memory.csv")
        self.assertEqual(parsed.format, "csv")
        np.testing.assert_array_equal(parsed.values, ironfit.read_samples(WWR).values)

    def test_numpy_values_are_the_file(self):
        values = np.loadtxt(WWR, delimiter=",", skiprows=1)
        samples = ironfit.read_samples(WWR)
        np.testing.assert_array_equal(samples.values, values)
        self.assertEqual(samples.imus, ["0"] * len(values))
        self.assertIsNone(samples.accel)
        from_file = ironfit.fit(WWR, sensor="ak8963")
        for given in (values, values.astype(np.int32), values.tolist(), samples,
                      ironfit.Samples(values)):
            with self.subTest(type(given).__name__):
                from_values = ironfit.fit(given, sensor="ak8963")
                self.assertEqual(from_values.offset_ut.tolist(), from_file.offset_ut.tolist())
                self.assertEqual(from_values.soft_iron.tolist(), from_file.soft_iron.tolist())
                self.assertEqual(from_values.radius_ut, from_file.radius_ut)
                self.assertEqual(from_values.stddev.soft_iron.tolist(),
                                 from_file.stddev.soft_iron.tolist())
                self.assertEqual(from_values.rms_ut, from_file.rms_ut)
                self.assertEqual(from_values.residuals.tolist(), from_file.residuals.tolist())

    def test_accel_values_are_the_files(self):
        path = cli.dataset("ckexplorer-lsm9ds1-accel", "acc_mag_log.csv")
        options = {"input_scale": 100, "columns": "mx,my,mz", "accel_columns": "ax,ay,az"}
        samples = ironfit.read_samples(path, **options)
        from_file = ironfit.fit(samples, **options)
        from_values = ironfit.fit(ironfit.Samples(samples.values, accel=samples.accel),
                                  **options)
        self.assertTrue(from_values.aligned)
        self.assertEqual(from_values.rotation.tolist(), from_file.rotation.tolist())
        self.assertEqual(from_values.correction.tolist(), from_file.correction.tolist())

    def test_write_is_what_fit_writes(self):
        flags = ["--sensor=ak8963", "--asa=176,178,165"]
        names = ["json", "header", "report"]
        done = cli.run("fit", *flags, *[f"--{n}={self.path('cli.' + n)}" for n in names], WWR)
        self.assertEqual(done.returncode, 0, done.stderr)
        result = ironfit.fit(WWR, sensor="ak8963", asa=(176, 178, 165))
        result.write(**{n: self.path("py." + n) for n in names})
        # The header and the HTML report say when they were made.
        def contents(path):
            with open(path, encoding="utf-8") as written:
                return re.sub(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", "(time) UTC", written.read())
        for name in names:
            with self.subTest(name):
                self.assertEqual(contents(self.path("py." + name)),
                                 contents(self.path("cli." + name)))

    def assert_error_is_the_command_lines(self, error_class, call, flags, path):
        done = cli.run("fit", *flags, path)
        with self.assertRaises(error_class) as raised:
            call()
        error = raised.exception
        self.assertIsInstance(error, ironfit.Error)
        self.assertEqual(error.exit_status, done.returncode)
        self.assertEqual(int(error.code), done.returncode)
        self.assertEqual(str(error), cli.message(done))
        self.assertEqual(error.message, cli.message(done))

    def test_missing_file_is_the_command_lines_error(self):
        missing = self.path("missing.csv")
        self.assert_error_is_the_command_lines(
            ironfit.BadInputError, lambda: ironfit.fit(missing), [], missing)
        self.assert_error_is_the_command_lines(
            ironfit.BadInputError, lambda: ironfit.read_samples(missing), [], missing)

    def test_bad_option_value_is_the_command_lines_error(self):
        self.assert_error_is_the_command_lines(
            ironfit.BadInputError, lambda: ironfit.fit(WWR, field_ut="48uT"),
            ["--field_ut=48uT"], WWR)
        self.assert_error_is_the_command_lines(
            ironfit.BadInputError, lambda: ironfit.fit(WWR, sensor="ak8963", asa=(1, 2)),
            ["--sensor=ak8963", "--asa=1,2"], WWR)
        with self.assertRaises(ValueError):  # BadInputError is one.
            ironfit.fit(WWR, no_such_flag=1)

    def test_numpy_arrays_as_options_are_their_values(self):
        as_tuples = ironfit.fit(WWR, sensor="ak8963", asa=(176, 178, 165),
                                location=(45.07, 7.69, 240.0), date="2026-06-01")
        as_arrays = ironfit.fit(WWR, sensor="ak8963", asa=np.array([176, 178, 165]),
                                location=np.array([45.07, 7.69, 240.0]), date="2026-06-01")
        self.assertEqual(as_arrays.to_json(), as_tuples.to_json())

    def test_values_in_memory_meet_the_rule_of_a_files_rows(self):
        # Half counts in a file: the command line refuses them (exit 2); in an array, too.
        values = ironfit.read_samples(WWR, sensor="ak8963").values + 0.5
        half_counts = self.path("half_counts.csv")
        np.savetxt(half_counts, values, delimiter=",", header="x,y,z", comments="", fmt="%.1f")
        done = cli.run("fit", "--sensor=ak8963", half_counts)
        self.assertEqual(done.returncode, 2, done.stderr)
        self.assertIn("is not a whole count", cli.message(done))
        with self.assertRaises(ironfit.BadInputError) as raised:
            ironfit.fit(values, sensor="ak8963")
        self.assertIn("is not a whole count", str(raised.exception))
        self.assertEqual(raised.exception.exit_status, 2)

    def test_a_gate_of_the_wrong_type_is_a_type_error_naming_it(self):
        with self.assertRaisesRegex(TypeError, "max_rms_percent"):
            ironfit.fit(WWR, gates={"max_rms_percent": "2"})
        with self.assertRaisesRegex(TypeError, "field_range_ut"):
            ironfit.fit(WWR, gates={"field_range_ut": 5})

    def test_missing_field_model_is_unavailable(self):
        # The model's directory is read from the environment: another process, as for the CLI.
        env = dict(os.environ, IRONFIT_MAGNETIC_DIR=self.temp.name)
        flags = ["--location=48.14,11.58", "--date=2025-06-01"]
        done = cli.run("fit", *flags, WWR, env=env)
        self.assertEqual(done.returncode, 1, done.stderr)
        script = ("import ironfit, sys\n"
                  "try:\n"
                  f"    ironfit.fit({WWR!r}, location=(48.14, 11.58), date='2025-06-01')\n"
                  "except ironfit.UnavailableError as e:\n"
                  "    print(e.exit_status, e.message)\n")
        python = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                                env=env, check=True)
        self.assertEqual(python.stdout, f"1 {cli.message(done)}\n")

    def test_array_of_another_shape_is_bad_input(self):
        with self.assertRaises(ironfit.BadInputError) as raised:
            ironfit.fit(np.zeros((10, 2)))
        self.assertEqual(raised.exception.code, ironfit.Code.BAD_INPUT)
        with self.assertRaises(ironfit.BadInputError):
            ironfit.Samples([[1.0, 2.0, float("nan")]])
        with self.assertRaises(TypeError):
            ironfit.fit(WWR, sensor={"a": 1})

    def test_several_imus_are_in_imus_and_not_a_failure(self):
        result = ironfit.fit(PX4)  # Two IMUs, too few samples for either: exit 3, no exception.
        self.assertEqual(result.outcome.code, ironfit.Code.UNDETERMINED)
        self.assertEqual(result.verdict, "fail")
        self.assertEqual(len(result.imus), 2)
        self.assertFalse(any(imu.fit_ok for imu in result.imus))
        with self.assertRaises(ValueError) as raised:
            result.offset_ut
        self.assertIn("2 IMUs", str(raised.exception))
        self.assertIn(result.imus[1].imu, str(raised.exception))

    def test_output_without_a_fit_is_the_command_lines_error(self):
        result = ironfit.fit(PX4)
        parm = self.path("px4.parm")
        self.assert_error_is_the_command_lines(
            ironfit.UndeterminedError, lambda: result.write(ardupilot=parm),
            ["--ardupilot=" + parm], PX4)
        self.assertFalse(os.path.exists(parm))

    def test_options_keep_the_flags_text(self):
        result = ironfit.fit(WWR, sensor="ak8963", asa=(176, 178, 165), input_scale=None,
                             spacing_ut=np.float64(0.5), ak8963_bits=np.int64(16))
        self.assertEqual(result.options, {"sensor": "ak8963", "asa": "176,178,165",
                                          "spacing_ut": "0.5", "ak8963_bits": "16"})

    def test_fit_lets_other_threads_run(self):
        # A fit of 22,745 samples takes about 60 ms: with the GIL released during it, this thread
        # wakes from each 1 ms sleep meanwhile; holding it, only between the fits.
        samples = ironfit.read_samples(cli.dataset("tomisuarez-qmc5883l-filtered", "samples.csv"))
        fitting = threading.Thread(target=lambda: [ironfit.fit(samples) for _ in range(3)])
        fitting.start()
        wakes = 0
        while fitting.is_alive():
            time.sleep(0.001)
            wakes += 1
        fitting.join()
        self.assertGreater(wakes, 10)


if __name__ == "__main__":
    unittest.main()
