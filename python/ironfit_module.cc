// The Python module `ironfit`: ironfit's public C++ interface (include/ironfit/ironfit.h) with
// NumPy arrays for its vectors and matrices and keyword arguments for the flags of `ironfit fit`
// (docs/library.md). It uses that header only, so its numbers are the command line's.
//
// One translation unit: pybind11's templates make each file slow to compile, and most of the
// cost is in the headers. The attributes of an IMU's result are one table (kImuAttributes), so
// the per-IMU class and the single-IMU shortcuts on Result share one instantiation each.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ironfit/ironfit.h"

namespace py = pybind11;
namespace api = ironfit::api;

namespace {

// The exception classes, by Code; made once in PYBIND11_MODULE and looked up on the module
// when raised (a static py::object would outlive the interpreter).
const char* ErrorClassName(api::Code code) {
  switch (code) {
    case api::Code::kUnavailable:
      return "UnavailableError";
    case api::Code::kBadInput:
      return "BadInputError";
    case api::Code::kUndetermined:
      return "UndeterminedError";
    case api::Code::kGateFailed:
      return "GateFailedError";
    case api::Code::kOk:
      break;
  }
  return "Error";
}

// Raises the exception of `status`'s code, carrying the command line's message.
[[noreturn]] void Raise(const api::Status& status) {
  py::object error_class = py::module_::import("ironfit").attr(ErrorClassName(status.code()));
  py::object error = error_class(status.message());
  error.attr("message") = status.message();
  error.attr("code") = py::cast(status.code());
  error.attr("exit_status") = status.exit_status();
  PyErr_SetObject(error_class.ptr(), error.ptr());
  throw py::error_already_set();
}

void Check(const api::Status& status) {
  if (!status.ok()) Raise(status);
}

// A keyword's value as the flag's text: "176,178,165" from (176, 178, 165), "0.033333" from
// 0.033333 (Python's shortest text that reads back as the same double, so the option is the
// number given), paths as os.fspath gives them.
std::string OptionText(const std::string& name, py::handle value, bool in_list = false) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) {
    return py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
  }
  // A NumPy array (which has __index__ and __float__ but is a list of values) as a sequence.
  if (!in_list && py::isinstance<py::array>(value) &&
      py::reinterpret_borrow<py::array>(value).ndim() > 0) {
    return OptionText(name, value.attr("tolist")(), in_list);
  }
  if (py::hasattr(value, "__index__")) {  // int, and NumPy's integer types.
    PyObject* index = PyNumber_Index(value.ptr());
    if (index == nullptr) throw py::error_already_set();
    return py::str(py::reinterpret_steal<py::object>(index));
  }
  if (py::hasattr(value, "__float__")) {  // float, and NumPy's floating types.
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  }
  if (!in_list && py::isinstance<py::sequence>(value)) {  // Not a dict or a set.
    std::string text;
    for (py::handle item : value) {
      if (!text.empty()) text += ",";
      text += OptionText(name, item, true);
    }
    return text;
  }
  throw py::type_error(name + ": a number, text, a path or a sequence of numbers is needed, not " +
                       py::str(py::type::of(value).attr("__name__")).cast<std::string>());
}

// Keyword arguments -> options, over `base`: None leaves a flag at the command line's default.
api::Options MakeOptions(const py::dict& keywords, const py::object& gates,
                         api::Options base = {}) {
  for (auto item : keywords) {
    std::string name = py::str(item.first);
    if (item.second.is_none()) {
      base.parameters.erase(name);
    } else {
      base.parameters[name] = OptionText(name, item.second);
    }
  }
  if (!gates.is_none()) {
    for (auto item : gates.cast<py::dict>()) {
      std::string name = py::str(item.first);
      // The command line's one flag for the two bounds, which the options hold as two gates.
      try {
        if (name == "field_range_ut") {
          auto range = item.second.cast<std::vector<double>>();
          if (range.size() != 2) throw py::value_error("field_range_ut: two numbers are needed");
          base.SetGate("min_field_ut", range[0]).SetGate("max_field_ut", range[1]);
        } else {
          base.SetGate(name, item.second.cast<double>());
        }
      } catch (const py::cast_error&) {
        throw py::type_error(
            "gate " + name + ": " + (name == "field_range_ut" ? "two numbers" : "a number") +
            " is needed, not " +
            py::str(py::type::of(item.second).attr("__name__")).cast<std::string>());
      }
    }
  }
  return base;
}

py::array_t<double> Vector(const api::Vector3& v) {
  py::array_t<double> array(3);
  for (int i = 0; i < 3; ++i) array.mutable_at(i) = v[i];
  return array;
}

py::array_t<double> Matrix(const api::Matrix3& m) {
  py::array_t<double> array({3, 3});
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) array.mutable_at(row, column) = m[row][column];
  }
  return array;
}

py::array_t<double> Rows(const std::vector<api::Vector3>& rows) {
  py::array_t<double> array({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  auto out = array.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) out(i, axis) = rows[i][axis];
  }
  return array;
}

// An N×3 array-like as rows; BadInputError for another shape, as a malformed file would be.
std::vector<api::Vector3> RowsFrom(const py::handle& object, const char* what) {
  auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!array) {
    PyErr_Clear();
    throw py::type_error(std::string(what) +
                         ": a path, an ironfit.Samples or an N×3 array is "
                         "needed, not " +
                         py::str(py::type::of(object).attr("__name__")).cast<std::string>());
  }
  if (array.ndim() != 2 || array.shape(1) != 3) {
    std::string shape = py::str(array.attr("shape"));
    Raise(api::Status(api::Code::kBadInput,
                      std::string(what) + ": an N×3 array is needed, not one of shape " + shape));
  }
  std::vector<api::Vector3> rows(array.shape(0));
  auto in = array.unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = {in(i, 0), in(i, 1), in(i, 2)};
  return rows;
}

api::Samples SamplesFromArrays(const py::object& values, const py::object& accel,
                               const std::string& source) {
  std::vector<api::Vector3> rows = RowsFrom(values, "values");
  std::vector<api::Vector3> accel_rows;
  if (!accel.is_none()) accel_rows = RowsFrom(accel, "accel");
  api::Samples samples;
  api::Status status;
  {
    py::gil_scoped_release release;
    status = api::SamplesFromValues(rows, accel_rows, source, &samples);
  }
  Check(status);
  return samples;
}

api::Samples ReadSamples(const std::string& path, const api::Options& options) {
  api::Samples samples;
  api::Status status;
  {
    py::gil_scoped_release release;
    status = api::ReadSamples(path, options, &samples);
  }
  Check(status);
  return samples;
}

// What fit() and apply() take as samples: a path (read with `options`), an ironfit.Samples, or
// an N×3 array of values as written.
class SamplesArgument {
 public:
  SamplesArgument(const py::object& object, const api::Options& options) {
    if (py::isinstance<api::Samples>(object)) {
      given_ = &object.cast<const api::Samples&>();
    } else if (py::isinstance<py::str>(object) || py::hasattr(object, "__fspath__")) {
      owned_ = ReadSamples(OptionText("samples", object), options);
    } else {
      owned_ = SamplesFromArrays(object, py::none(), "<array>");
    }
  }
  const api::Samples& get() const { return given_ != nullptr ? *given_ : owned_; }

 private:
  const api::Samples* given_ = nullptr;
  api::Samples owned_;
};

// A calibration with the options it was made with: apply() reads a file as the fit read its.
struct FitResult {
  api::Result result;
  api::Options options;
};
using FitResultPtr = std::shared_ptr<FitResult>;

// One IMU of a FitResult, which it keeps alive.
struct ImuView {
  FitResultPtr owner;
  std::size_t index;
  const api::ImuResult& get() const { return owner->result.imus()[index]; }
};

// The one IMU of a result, for the shortcuts on Result; several IMUs are an error naming them.
const api::ImuResult& SingleImu(const FitResult& fit, const char* attribute) {
  const std::vector<api::ImuResult>& imus = fit.result.imus();
  if (imus.size() == 1) return imus[0];
  std::string names;
  for (const api::ImuResult& imu : imus) names += (names.empty() ? "" : ", ") + imu.imu;
  throw py::value_error("this result has " + std::to_string(imus.size()) + " IMUs (" + names +
                        "): take ." + attribute + " of one of result.imus");
}

py::object Namespace(const py::dict& fields) {
  return py::module_::import("types").attr("SimpleNamespace")(**fields);
}

// Values the model fixed or there is no fit for are None rather than the header's zeros.
py::object IfFit(const api::ImuResult& imu, py::object value) {
  return imu.fit_ok ? std::move(value) : py::none();
}

struct ImuAttribute {
  const char* name;
  py::object (*get)(const api::ImuResult&);
  const char* doc;
};

// Every attribute of an IMU's result, on ImuResult and (for a result of one IMU) on Result.
const ImuAttribute kImuAttributes[] = {
    {"imu", [](const api::ImuResult& i) -> py::object { return py::str(i.imu); },
     "The IMU's name: \"0\" without an IMU column."},
    {"status", [](const api::ImuResult& i) { return py::cast(i.status); },
     "Why this IMU could not be calibrated (Code.UNDETERMINED), when it could not."},
    {"samples_read", [](const api::ImuResult& i) { return py::cast(i.samples_read); }, ""},
    {"samples_saturated", [](const api::ImuResult& i) { return py::cast(i.samples_saturated); },
     ""},
    {"samples_used", [](const api::ImuResult& i) { return py::cast(i.samples_used); },
     "Samples the fit kept: neither saturated, left out for spacing, nor an outlier."},
    {"outliers", [](const api::ImuResult& i) { return py::cast(i.outliers); }, ""},
    {"minmax",
     [](const api::ImuResult& i) -> py::object {
       const api::MinMax& m = i.minmax;
       if (!m.ok) return py::none();
       return Namespace(py::dict(
           py::arg("offset_ut") = Vector(m.offset_ut), py::arg("scale_ut") = Vector(m.scale_ut),
           py::arg("average_ut") = m.average_ut, py::arg("min_ut") = Vector(m.min_ut),
           py::arg("max_ut") = Vector(m.max_ut), py::arg("rms_ut") = m.rms_ut));
     },
     "The classic min/max method: offset_ut, scale_ut (half ranges), average_ut (their mean, the "
     "radius), min_ut, max_ut, rms_ut; None without samples."},
    {"fit_ok", [](const api::ImuResult& i) { return py::cast(i.fit_ok); }, ""},
    {"model", [](const api::ImuResult& i) { return IfFit(i, py::str(i.model)); },
     "\"full\", \"diagonal\" or \"sphere\"; None without a fit."},
    {"offset_ut", [](const api::ImuResult& i) { return IfFit(i, Vector(i.offset_ut)); },
     "Hard iron, µT: calibrated = soft_iron · (measured_ut − offset_ut)."},
    {"soft_iron", [](const api::ImuResult& i) { return IfFit(i, Matrix(i.soft_iron)); },
     "3×3, symmetric."},
    {"radius_ut", [](const api::ImuResult& i) { return IfFit(i, py::float_(i.radius_ut)); }, ""},
    {"stddev",
     [](const api::ImuResult& i) {
       return IfFit(i, Namespace(py::dict(py::arg("offset_ut") = Vector(i.offset_stddev_ut),
                                          py::arg("soft_iron") = Matrix(i.soft_iron_stddev),
                                          py::arg("radius_ut") = i.radius_stddev_ut)));
     },
     "1σ standard errors from the fit's covariance: offset_ut, soft_iron (0 where the model fixes "
     "an entry), radius_ut."},
    {"rms_ut", [](const api::ImuResult& i) { return IfFit(i, py::float_(i.rms_ut)); },
     "Residual rms over the samples the fit kept."},
    {"rms_percent", [](const api::ImuResult& i) { return IfFit(i, py::float_(i.rms_percent)); },
     ""},
    {"coverage",
     [](const api::ImuResult& i) -> py::object {
       return i.minmax.ok ? py::object(py::float_(i.coverage)) : py::none();
     },
     "Share of the 100 equal-area cells of directions the samples hit (the calibration file's "
     "coverage; without a fit, of the min/max-calibrated samples); None without min/max."},
    {"residuals",
     [](const api::ImuResult& i) -> py::object {
       return py::array_t<double>(i.residuals_ut.size(), i.residuals_ut.data());
     },
     "|soft_iron · (m − offset_ut)| − radius_ut in µT for each sample the fit was given, in "
     "order, outliers included."},
    {"outlier",
     [](const api::ImuResult& i) -> py::object {
       py::array_t<bool> flags(i.outlier.size());
       for (std::size_t k = 0; k < i.outlier.size(); ++k) flags.mutable_at(k) = i.outlier[k];
       return std::move(flags);
     },
     "Per sample of residuals: whether the fit left it out as an outlier."},
    {"aligned", [](const api::ImuResult& i) { return py::cast(i.aligned); }, ""},
    {"rotation",
     [](const api::ImuResult& i) -> py::object {
       return i.aligned ? py::object(Matrix(i.rotation)) : py::none();
     },
     "Magnetometer (calibrated) -> accelerometer axes; None when not aligned."},
    {"correction", [](const api::ImuResult& i) { return IfFit(i, Matrix(i.correction)); },
     "rotation · soft_iron when aligned, else soft_iron."},
    {"dip_deg",
     [](const api::ImuResult& i) -> py::object {
       return i.aligned ? py::object(py::float_(i.dip_deg)) : py::none();
     },
     ""},
    {"gates",
     [](const api::ImuResult& i) -> py::object {
       py::list gates;
       for (const api::Gate& g : i.gates) {
         gates.append(
             Namespace(py::dict(py::arg("name") = g.name, py::arg("value") = g.value,
                                py::arg("limit") = g.limit, py::arg("passed") = g.passed)));
       }
       return std::move(gates);
     },
     "Every gate that is on, passed or not: name (the flag's), value, limit, passed."},
    {"failed_gates",
     [](const api::ImuResult& i) -> py::object {
       py::list names;
       for (const api::Gate& g : i.gates) {
         if (!g.passed) names.append(g.name);
       }
       return std::move(names);
     },
     "The names of the gates that fail."},
    {"warnings", [](const api::ImuResult& i) { return py::cast(i.warnings); }, ""},
};

FitResultPtr Fit(const py::object& samples, const py::object& gates, const py::kwargs& options) {
  auto fit = std::make_shared<FitResult>();
  fit->options = MakeOptions(options, gates);
  SamplesArgument input(samples, fit->options);
  api::Status status;
  {
    py::gil_scoped_release release;
    status = api::Calibrate(input.get(), fit->options, &fit->result);
  }
  Check(status);
  return fit;
}

py::array_t<double> Apply(const FitResult& calibration, const py::object& samples,
                          const py::kwargs& options) {
  SamplesArgument input(samples, MakeOptions(options, py::none(), calibration.options));
  std::vector<api::Vector3> calibrated_ut;
  api::Status status;
  {
    py::gil_scoped_release release;
    status = api::Apply(calibration.result, input.get(), &calibrated_ut);
  }
  Check(status);
  return Rows(calibrated_ut);
}

std::string PathText(const py::object& path) {
  return path.is_none() ? std::string() : OptionText("path", path);
}

void Write(const FitResult& fit, const py::object& json, const py::object& header,
           const py::object& report, const py::object& plots, const py::object& ardupilot,
           const py::object& px4) {
  api::OutputFiles files;
  files.json = PathText(json);
  files.header = PathText(header);
  files.report = PathText(report);
  files.plots_dir = PathText(plots);
  files.ardupilot = PathText(ardupilot);
  files.px4 = PathText(px4);
  api::Status status;
  {
    py::gil_scoped_release release;
    status = fit.result.Write(files);
  }
  Check(status);
}

void DefineErrors(py::module_& m) {
  PyObject* error = PyErr_NewExceptionWithDoc(
      "ironfit.Error",
      "A failure of ironfit, with the command line's message (str(error), .message), its "
      ".code (ironfit.Code) and the .exit_status `ironfit fit` would end with.",
      PyExc_Exception, nullptr);
  m.attr("Error") = py::reinterpret_steal<py::object>(error);
  struct Subclass {
    api::Code code;
    PyObject* builtin;  // A second base, or null.
    const char* doc;
  };
  const Subclass subclasses[] = {
      {api::Code::kUnavailable, nullptr, "A resource ironfit needs is missing (exit status 1)."},
      {api::Code::kBadInput, PyExc_ValueError, "A malformed file or option (exit status 2)."},
      {api::Code::kUndetermined, nullptr,
       "The samples cannot determine what was asked (exit status 3)."},
      {api::Code::kGateFailed, nullptr, "A quality gate fails (exit status 4)."},
  };
  for (const Subclass& subclass : subclasses) {
    const std::string name = ErrorClassName(subclass.code);
    py::tuple bases = subclass.builtin != nullptr
                          ? py::make_tuple(m.attr("Error"), py::handle(subclass.builtin))
                          : py::make_tuple(m.attr("Error"));
    m.attr(name.c_str()) = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc(("ironfit." + name).c_str(), subclass.doc, bases.ptr(), nullptr));
  }
}

void DefineStatus(py::module_& m) {
  py::enum_<api::Code>(m, "Code", "How a call ended, numbered as `ironfit` exits.")
      .value("OK", api::Code::kOk)
      .value("UNAVAILABLE", api::Code::kUnavailable)
      .value("BAD_INPUT", api::Code::kBadInput)
      .value("UNDETERMINED", api::Code::kUndetermined)
      .value("GATE_FAILED", api::Code::kGateFailed);
  py::class_<api::Status>(m, "Status",
                          "How a calibration ended (Result.outcome, ImuResult.status).")
      .def_property_readonly("ok", &api::Status::ok)
      .def_property_readonly("code", &api::Status::code)
      .def_property_readonly("exit_status", &api::Status::exit_status)
      .def_property_readonly("message", &api::Status::message)
      .def("__repr__", [](const api::Status& s) {
        return "<ironfit.Status exit_status=" + std::to_string(s.exit_status()) +
               (s.message().empty() ? ""
                                    : " " + py::repr(py::str(s.message())).cast<std::string>()) +
               ">";
      });
}

void DefineSamples(py::module_& m) {
  py::class_<api::Samples>(m, "Samples",
                           "A samples table: the field values as written, with each row's IMU and "
                           "accelerometer values when the input has them.")
      .def(py::init(&SamplesFromArrays), py::arg("values"), py::arg("accel") = py::none(),
           py::arg("source") = "<array>",
           "Samples of one IMU from an N×3 array of values as written (counts, or the unit the "
           "sensor options turn into µT), and optionally an N×3 array of accelerometer values.")
      .def("__len__", &api::Samples::size)
      .def_property_readonly(
          "values", [](const api::Samples& s) { return Rows(s.values()); },
          "N×3 array, as written.")
      .def_property_readonly("imus", &api::Samples::imus,
                             "Each row's IMU name (\"0\" without an IMU column).")
      .def_property_readonly(
          "accel",
          [](const api::Samples& s) -> py::object {
            std::vector<api::Vector3> accel = s.accel();
            return accel.empty() ? py::none() : py::object(Rows(accel));
          },
          "N×3 array, or None without accelerometer values.")
      .def_property_readonly("source", &api::Samples::source)
      .def_property_readonly("format", &api::Samples::format,
                             "\"csv\", \"motioncal\", \"ulog\" or \"values\".")
      .def("__repr__", [](const api::Samples& s) {
        return "<ironfit.Samples " + std::to_string(s.size()) + " rows of " +
               py::repr(py::str(s.source())).cast<std::string>() + " (" + s.format() + ")>";
      });
}

void DefineResults(py::module_& m) {
  py::class_<ImuView> imu_class(m, "ImuResult", "One IMU's calibration (Result.imus).");
  py::class_<FitResult, FitResultPtr> result_class(
      m, "Result",
      "A calibration, as `ironfit fit` makes it. The attributes of ImuResult are also on the "
      "result itself when it has one IMU.");
  for (const ImuAttribute& attribute : kImuAttributes) {
    auto get = attribute.get;
    imu_class.def_property_readonly(
        attribute.name, [get](const ImuView& view) { return get(view.get()); }, attribute.doc);
    const char* name = attribute.name;
    result_class.def_property_readonly(
        attribute.name, [get, name](const FitResult& fit) { return get(SingleImu(fit, name)); },
        attribute.doc);
  }
  imu_class.def_property_readonly(
      "verdict", [](const ImuView& view) { return view.get().verdict; },
      "\"pass\", \"fail\", or \"\" without a fit.");
  imu_class.def("__repr__", [](const ImuView& view) {
    return "<ironfit.ImuResult " + py::repr(py::str(view.get().imu)).cast<std::string>() +
           " verdict=" + py::repr(py::str(view.get().verdict)).cast<std::string>() + ">";
  });

  result_class
      .def_property_readonly("imus",
                             [](const FitResultPtr& fit) {
                               py::list imus;
                               for (std::size_t i = 0; i < fit->result.imus().size(); ++i) {
                                 imus.append(ImuView{fit, i});
                               }
                               return imus;
                             })
      .def_property_readonly(
          "verdict", [](const FitResult& fit) { return fit.result.verdict(); },
          "\"pass\" when every IMU was calibrated and passes its gates, else \"fail\".")
      .def_property_readonly(
          "outcome", [](const FitResult& fit) { return fit.result.outcome(); },
          "The worst IMU's Status, as `ironfit fit` would exit: ok, UNDETERMINED or GATE_FAILED.")
      .def_property_readonly(
          "options", [](const FitResult& fit) { return fit.options.parameters; },
          "The flags the calibration was made with, as text.")
      .def(
          "report",
          [](const FitResult& fit) {
            py::gil_scoped_release release;
            return fit.result.ToText();
          },
          "The report `ironfit fit` prints.")
      .def(
          "to_json",
          [](const FitResult& fit) {
            py::gil_scoped_release release;
            return fit.result.ToJson();
          },
          "The calibration file `ironfit fit --json` writes (docs/calibration-format.md).")
      .def("write", &Write, py::kw_only(), py::arg("json") = py::none(),
           py::arg("header") = py::none(), py::arg("report") = py::none(),
           py::arg("plots") = py::none(), py::arg("ardupilot") = py::none(),
           py::arg("px4") = py::none(),
           "Writes the outputs named, as `ironfit fit` does with these flags: all or none.")
      .def("__repr__", [](const FitResult& fit) {
        std::string imus;
        for (const api::ImuResult& imu : fit.result.imus()) {
          imus += (imus.empty() ? "" : ", ") + py::repr(py::str(imu.imu)).cast<std::string>();
        }
        return "<ironfit.Result verdict=" +
               py::repr(py::str(fit.result.verdict())).cast<std::string>() + " imus=[" + imus +
               "]>";
      });
}

}  // namespace

PYBIND11_MODULE(ironfit, m) {
  m.doc() =
      "Magnetometer calibration by nonlinear least squares: ironfit's library, with the "
      "numbers of `ironfit fit`.";
  m.attr("__version__") = api::Version();
  DefineErrors(m);
  DefineStatus(m);
  DefineSamples(m);
  DefineResults(m);

  m.def(
      "read_samples",
      [](const py::object& path, const py::kwargs& options) {
        return ReadSamples(OptionText("path", path), MakeOptions(options, py::none()));
      },
      py::arg("path"),
      "Reads a samples file in any format `ironfit fit` reads, as the keyword options (its "
      "flags: columns, imu_column, format, accel_columns, sensor, ...) say.");
  m.def(
      "parse_samples",
      [](const py::object& data, const std::string& source, const py::kwargs& options) {
        std::string bytes = py::isinstance<py::bytes>(data) ? data.cast<std::string>()
                                                            : py::str(data).cast<std::string>();
        api::Samples samples;
        api::Status status;
        api::Options parsed = MakeOptions(options, py::none());
        {
          py::gil_scoped_release release;
          status = api::ParseSamples(bytes, source, parsed, &samples);
        }
        Check(status);
        return samples;
      },
      py::arg("data"), py::kw_only(), py::arg("source") = "<bytes>",
      "read_samples() of a file's contents (bytes or str); source names it in messages.");
  m.def("fit", &Fit, py::arg("samples"), py::kw_only(), py::arg("gates") = py::none(),
        "Calibrates every IMU of the samples (a path, an ironfit.Samples, or an N×3 array of "
        "values as written) as `ironfit fit` does: keyword options are its flags (numbers and "
        "sequences become their text, None the default); gates={'max_rms_percent': 2, ...} sets "
        "the quality gates. Raises ironfit.Error for what `ironfit fit` refuses; a calibration "
        "the samples cannot determine, or that fails a gate, is a Result (see .outcome).");
  m.def("apply", &Apply, py::arg("calibration"), py::arg("samples"),
        "The calibration applied to each row of the samples (a path, read as the fit read its "
        "file unless keyword options say otherwise, an ironfit.Samples, or an N×3 array): an N×3 "
        "array of µT, NaN for rows that are saturated or of an IMU without a calibration.");
}
