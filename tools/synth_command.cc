#include "tools/synth_command.h"

#include <gflags/gflags.h>

#include <cmath>
#include <iostream>
#include <random>

#include "common/atomic_file.h"
#include "io/json_format.h"
#include "io/samples_writer.h"
#include "io/truth_json.h"
#include "solver/synthetic.h"
#include "tools/command_line.h"
#include "tools/sensor_flags.h"

DEFINE_int32(samples, 5000, "synth: number of samples");
DEFINE_string(offset_ut, "25,-40,12", "synth: hard-iron offset, µT");
DEFINE_string(axis_scales, "1,1,1", "synth: soft-iron principal scales");
DEFINE_string(rotation_deg, "0,0,0", "synth: rotation of the principal axes, degrees about x,y,z");
DEFINE_string(soft_iron_matrix, "",
              "synth: the full distortion matrix A (9 numbers, row-major; may be non-symmetric), "
              "instead of --axis_scales and --rotation_deg");
DEFINE_double(noise_ut, 0.3, "synth: Gaussian noise per axis, µT");
DEFINE_string(coverage, "full", "synth: full, hemisphere, band, cap or plane");
DEFINE_double(band_deg, 35.0, "synth: half-width of --coverage=band, degrees of latitude");
DEFINE_double(cap_deg, 30.0, "synth: radius of --coverage=cap, degrees");
DEFINE_double(outlier_fraction, 0.0, "synth: share of samples with a gross spike added");
DEFINE_double(outlier_min_ut, 10.0, "synth: smallest spike, µT");
DEFINE_double(outlier_max_ut, 50.0, "synth: largest spike, µT");
DEFINE_double(saturated_fraction, 0.0,
              "synth, counts sensors: share of samples with one axis at the output limit");
DEFINE_uint64(seed, 1, "synth: random seed");
DEFINE_string(output, "",
              "synth: the samples CSV to write; apply: the CSV to write (default stdout)");

namespace ironfit {
namespace {

Status OptionsFromFlags(SyntheticOptions* options) {
  options->samples = FLAGS_samples;
  options->field_ut = FLAGS_field_ut > 0.0 ? FLAGS_field_ut : 48.0;
  std::vector<double> values;
  Status status = ParseNumberList("offset_ut", FLAGS_offset_ut, 3, &values);
  if (!status.ok()) return status;
  options->offset_ut = Eigen::Vector3d(values[0], values[1], values[2]);
  if (!FLAGS_soft_iron_matrix.empty()) {
    status = ParseNumberList("soft_iron_matrix", FLAGS_soft_iron_matrix, 9, &values);
    if (!status.ok()) return status;
    options->distortion =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(values.data());
  } else {
    status = ParseNumberList("axis_scales", FLAGS_axis_scales, 3, &values);
    if (!status.ok()) return status;
    const Eigen::Vector3d scales(values[0], values[1], values[2]);
    if (!(scales.minCoeff() > 0.0)) return Status::BadInput("--axis_scales must be positive");
    status = ParseNumberList("rotation_deg", FLAGS_rotation_deg, 3, &values);
    if (!status.ok()) return status;
    options->distortion =
        DistortionFromAxes(scales, Eigen::Vector3d(values[0], values[1], values[2]));
  }
  options->noise_ut = FLAGS_noise_ut;
  if (!ParseCoverage(FLAGS_coverage, &options->coverage)) {
    return Status::BadInput("--coverage: '" + FLAGS_coverage +
                            "' is not full, hemisphere, band, cap or plane");
  }
  options->band_deg = FLAGS_band_deg;
  options->cap_deg = FLAGS_cap_deg;
  options->outlier_fraction = FLAGS_outlier_fraction;
  options->outlier_min_ut = FLAGS_outlier_min_ut;
  options->outlier_max_ut = FLAGS_outlier_max_ut;
  options->seed = FLAGS_seed;
  return options->Check();
}

}  // namespace

const char* SynthUsage() {
  return "  --samples=N  --field_ut=F (48)  --offset_ut=X,Y,Z  --noise_ut=S (0.3)  --seed=N\n"
         "  --axis_scales=A,B,C --rotation_deg=X,Y,Z   or   --soft_iron_matrix=9 numbers (A)\n"
         "  --coverage=full|hemisphere|band|cap|plane  --band_deg=35  --cap_deg=30\n"
         "  --outlier_fraction=F --outlier_min_ut=10 --outlier_max_ut=50\n"
         "  --sensor=ak8963|lis2mdl --asa=X,Y,Z --saturated_fraction=F   (raw counts)\n"
         "  --output=SAMPLES.csv (required)  --truth=TRUTH.json\n";
}

int RunSynthCommand(const std::vector<std::string>& arguments) {
  if (!arguments.empty()) {
    return ReportFailure(Status::BadInput("synth takes no files; name the output with --output"));
  }
  if (FLAGS_output.empty())
    return ReportFailure(Status::BadInput("synth needs --output=SAMPLES.csv"));
  SyntheticOptions options;
  Status status = OptionsFromFlags(&options);
  if (!status.ok()) return ReportFailure(status);
  SensorChain chain;
  status = SensorFromFlags(&chain);
  if (!status.ok()) return ReportFailure(status);
  if (!(FLAGS_saturated_fraction >= 0.0 && FLAGS_saturated_fraction <= 1.0)) {
    return ReportFailure(Status::BadInput("--saturated_fraction must be within 0..1"));
  }
  if (FLAGS_saturated_fraction > 0.0 && !chain.reads_counts()) {
    return ReportFailure(Status::BadInput("--saturated_fraction needs a counts sensor (--sensor)"));
  }

  const SyntheticSamples synthetic = MakeSyntheticSamples(options);
  std::vector<Eigen::Vector3d> values;
  values.reserve(synthetic.field_ut.size());
  std::mt19937_64 random(options.seed ^ 0x5a7u);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<int64_t> saturated_lines;
  for (std::size_t i = 0; i < synthetic.field_ut.size(); ++i) {
    Eigen::Vector3d raw = chain.ToRaw(synthetic.field_ut[i]);
    if (chain.reads_counts()) {
      for (int k = 0; k < 3; ++k) {
        raw[k] = std::clamp(std::round(raw[k]), chain.min_raw(), chain.max_raw());
      }
      if (uniform(random) < FLAGS_saturated_fraction) {
        // A magnet close by: one axis pinned at the register's limit.
        const int axis = static_cast<int>(uniform(random) * 3) % 3;
        raw[axis] = uniform(random) < 0.5 ? chain.saturation_high() : chain.saturation_low();
        saturated_lines.push_back(static_cast<int64_t>(i) + 2);
      }
    }
    values.push_back(raw);
  }
  status = WriteFileAtomically(FLAGS_output, SamplesToCsv(values, chain.reads_counts()));
  if (!status.ok()) return ReportFailure(status);

  if (!FLAGS_truth.empty()) {
    nlohmann::ordered_json truth = TruthToJson(synthetic.truth, options.noise_ut);
    const Eigen::Matrix3d& A = options.distortion;
    truth["distortion"] = {
        {A(0, 0), A(0, 1), A(0, 2)}, {A(1, 0), A(1, 1), A(1, 2)}, {A(2, 0), A(2, 1), A(2, 2)}};
    truth["samples"] = options.samples;
    truth["coverage"] = CoverageName(options.coverage);
    truth["seed"] = options.seed;
    truth["sensor"] = SensorModelName(chain.model());
    truth["outliers"] = synthetic.outliers;
    nlohmann::ordered_json outlier_lines = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < synthetic.outlier.size(); ++i) {
      if (synthetic.outlier[i]) outlier_lines.push_back(i + 2);  // Line 1 is the header.
    }
    truth["outlier_lines"] = outlier_lines;
    truth["saturated"] = saturated_lines.size();
    truth["saturated_lines"] = saturated_lines;
    status = WriteFileAtomically(FLAGS_truth, FormatJson(truth));
    if (!status.ok()) return ReportFailure(status);
  }
  std::cout << "wrote " << options.samples << " samples (" << synthetic.outliers << " outliers, "
            << saturated_lines.size() << " saturated) to " << FLAGS_output
            << (FLAGS_truth.empty() ? "" : " and the truth to " + FLAGS_truth) << "\n";
  return 0;
}

}  // namespace ironfit
