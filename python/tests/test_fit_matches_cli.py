"""ironfit.fit() gives the numbers `ironfit fit --json` prints, bit for bit (== on the doubles,
which the calibration file writes as the shortest text that reads back as the same double), on
the bundled recordings (datasets/README.md) and a two-IMU file made from one of them."""

import math
import os
import tempfile
import unittest

import numpy as np

import cli
import ironfit

WWR = cli.dataset("wwr-magcal", "samples.csv")


# name: (path, the command line's flags, fit()'s keywords). Both are written out in full, so
# that the module's conversion of keywords to flags is checked rather than repeated.
def cases(two_imus_path):
    return {
        "ak8963": (WWR, ["--sensor=ak8963"], {"sensor": "ak8963"}),
        "ak8963_asa": (WWR, ["--sensor=ak8963", "--asa=176,178,165"],
                       {"sensor": "ak8963", "asa": (176, 178, 165)}),
        "generic_gauss": (cli.dataset("ckexplorer-lsm9ds1", "samples.csv"),
                          ["--input_scale=100"], {"input_scale": 100}),
        "location_date": (cli.dataset("tomisuarez-qmc5883l-filtered", "samples.csv"),
                          ["--input_scale=0.033333", "--location=48.14,11.58,520",
                           "--date=2025-06-01"],
                          {"input_scale": 0.033333, "location": (48.14, 11.58, 520),
                           "date": "2025-06-01"}),
        "accel_alignment": (cli.dataset("ckexplorer-lsm9ds1-accel", "acc_mag_log.csv"),
                            ["--input_scale=100", "--columns=mx,my,mz",
                             "--accel_columns=ax,ay,az"],
                            {"input_scale": 100.0, "columns": ("mx", "my", "mz"),
                             "accel_columns": "ax,ay,az"}),
        "motioncal": (cli.dataset("wwr-magcal-motioncal", "board.log"), [], {}),
        "gate_fails": (WWR, ["--sensor=ak8963", "--max_rms_percent=1", "--model=diagonal"],
                       {"sensor": "ak8963", "gates": {"max_rms_percent": 1},
                        "model": "diagonal"}),
        "field_range_gate": (WWR, ["--sensor=ak8963", "--field_range_ut=30,45", "--min_coverage=0"],
                             {"sensor": "ak8963",
                              "gates": {"field_range_ut": (30, 45), "min_coverage": 0}}),
        "two_imus": (two_imus_path, ["--input_scale=0.15", "--imu_column=imu"],
                     {"input_scale": 0.15, "imu_column": "imu"}),
        "px4_two_imus_undetermined": (
            cli.dataset("px4-ulog", "sample_logging_tagged_and_default_params.ulg"), [], {}),
    }


class FitMatchesCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temp = tempfile.TemporaryDirectory()
        two_imus = os.path.join(cls.temp.name, "two_imus.csv")
        cli.write_two_imus(two_imus)
        cls.runs = {}
        for name, (path, flags, keywords) in cases(two_imus).items():
            parsed, text, exit_status = cli.fit_json(path, flags)
            cls.runs[name] = (path, flags, parsed, text, exit_status,
                              ironfit.fit(path, **keywords))

    @classmethod
    def tearDownClass(cls):
        cls.temp.cleanup()

    def test_numbers_are_the_command_lines(self):
        for name, (_, _, parsed, _, _, result) in self.runs.items():
            with self.subTest(name):
                self.assert_result_is(result, parsed)

    def assert_result_is(self, result, parsed):
        self.assertEqual([imu.imu for imu in result.imus], [imu["imu"] for imu in parsed["imus"]])
        for imu, expected in zip(result.imus, parsed["imus"]):
            self.assert_imu_is(imu, expected)

    def assert_imu_is(self, imu, expected):
        samples = expected["samples"]
        self.assertEqual(imu.samples_read, samples["read"])
        self.assertEqual(imu.samples_used, samples["used"])
        self.assertEqual(imu.samples_saturated, samples["saturated"])
        self.assertEqual(imu.outliers, samples["outliers"])
        self.assertEqual(imu.warnings, expected["warnings"])
        minmax = expected["minmax"]
        self.assertEqual(imu.minmax.offset_ut.tolist(), minmax["offset_ut"])
        self.assertEqual(imu.minmax.scale_ut.tolist(), minmax["scale_ut"])
        self.assertEqual(imu.minmax.average_ut, minmax["average_ut"])
        self.assertEqual(imu.minmax.min_ut.tolist(), minmax["min_ut"])
        self.assertEqual(imu.minmax.max_ut.tolist(), minmax["max_ut"])
        self.assertEqual(imu.minmax.rms_ut, minmax["residuals"]["rms_ut"])
        if "fit" not in expected:
            self.assertFalse(imu.fit_ok)
            self.assertEqual(imu.status.message, expected["error"])
            self.assertEqual(imu.status.code, ironfit.Code.UNDETERMINED)
            self.assertIsNone(imu.offset_ut)
            self.assertIsNone(imu.stddev)
            self.assertEqual(imu.coverage, expected["coverage"]["fraction"])
            self.assertEqual(imu.verdict, "")
            self.assertEqual(imu.gates, [])
            return
        fit = expected["fit"]
        self.assertTrue(imu.fit_ok)
        self.assertEqual(imu.model, fit["model"])
        self.assertEqual(imu.offset_ut.tolist(), fit["offset_ut"])
        self.assertEqual(imu.soft_iron.tolist(), fit["soft_iron"])
        self.assertEqual(imu.radius_ut, fit["radius_ut"])
        self.assertEqual(imu.stddev.offset_ut.tolist(), fit["offset_stddev_ut"])
        self.assertEqual(imu.stddev.soft_iron.tolist(), fit["soft_iron_stddev"])
        self.assertEqual(imu.stddev.radius_ut, fit["radius_stddev_ut"])
        self.assertEqual(imu.rms_ut, fit["residuals"]["rms_ut"])
        self.assertEqual(imu.rms_percent, fit["residuals"]["rms_percent"])
        self.assertEqual(imu.coverage, expected["coverage"]["fraction"])
        self.assertEqual(imu.verdict, expected["verdict"])
        self.assertEqual([(gate.name, gate.value, gate.limit, gate.passed) for gate in imu.gates],
                         [(gate["gate"], gate["value"], gate["limit"], gate["passed"])
                          for gate in expected["gates"]])
        self.assertEqual(imu.failed_gates, [gate["gate"] for gate in expected["failed_gates"]])
        # An alignment the samples could not determine is {"error": ...} in the file.
        alignment = expected.get("alignment", {})
        self.assertEqual(imu.aligned, "rotation" in alignment)
        if not imu.aligned:
            self.assertEqual(imu.correction.tolist(), fit["soft_iron"])
        else:
            self.assertEqual(imu.rotation.tolist(), alignment["rotation"])
            self.assertEqual(imu.correction.tolist(), alignment["correction"])
            self.assertEqual(imu.dip_deg, alignment["dip_deg"])
        # The residuals are not in the file: one per sample the fit was given (the outliers'
        # too, which samples_used leaves out); over the samples the fit kept, their rms is its.
        self.assertEqual(len(imu.residuals), imu.samples_used + imu.outliers)
        self.assertEqual(np.count_nonzero(imu.outlier), imu.outliers)
        kept = imu.residuals[~imu.outlier]
        self.assertAlmostEqual(math.sqrt(np.mean(kept**2)), imu.rms_ut, delta=1e-9 * imu.rms_ut)

    def test_outcome_is_the_exit_status(self):
        for name, (_, _, parsed, _, exit_status, result) in self.runs.items():
            with self.subTest(name):
                self.assertEqual(result.outcome.exit_status, exit_status)
                self.assertEqual(result.outcome.ok, exit_status == 0)
                calibrated = all("fit" in imu for imu in parsed["imus"])
                passes = all(imu.get("verdict") == "pass" for imu in parsed["imus"])
                self.assertEqual(result.verdict, "pass" if calibrated and passes else "fail")

    def test_to_json_is_the_calibration_file(self):
        # The same path read by both: the file names it (input.source), and nothing else in it
        # depends on the run (--date is given where --location is).
        for name, (_, _, _, text, _, result) in self.runs.items():
            with self.subTest(name):
                self.assertEqual(result.to_json(), text)

    def test_report_is_what_fit_prints(self):
        for name, (path, flags, _, _, _, result) in self.runs.items():
            with self.subTest(name):
                self.assertEqual(result.report(), cli.run("fit", *flags, path).stdout)

    def test_cases_cover_what_they_are_named_for(self):
        runs = self.runs
        self.assertTrue(runs["accel_alignment"][5].aligned)
        self.assertEqual(runs["gate_fails"][4], 4)
        self.assertEqual(runs["field_range_gate"][5].failed_gates, ["max_field_ut"])
        self.assertEqual(runs["px4_two_imus_undetermined"][4], 3)
        self.assertEqual(len(runs["two_imus"][5].imus), 2)
        self.assertIn("field_model", runs["location_date"][2]["imus"][0])
        self.assertEqual(runs["motioncal"][2]["input"]["format"], "motioncal")


if __name__ == "__main__":
    unittest.main()
