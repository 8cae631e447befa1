#include "tools/commands.h"

namespace ironfit {

// field_command.cc (declared here, beside its one use, rather than in commands.h).
int RunFieldCommand(const std::vector<std::string>& arguments);

const std::vector<Command>& CommandTable() {
  static const std::vector<Command> table = {
      {"fit", "fit [flags] SAMPLES.csv", "calibrate, print a report, write the outputs",
       "  --sensor=NAME        how to read the values: generic (default) or a chip of\n"
       "                       `ironfit sensors` (ak8963, hmc5883l, ...), raw counts\n"
       "  --sensor_range=G     full scale in gauss of a chip with several (default: its\n"
       "                       power-on range; `ironfit sensors` lists them)\n"
       "  --asa=X,Y,Z          AK8963 fuse-ROM sensitivity adjustment (0..255 each)\n"
       "  --ak8963_bits=16|14  AK8963 output bit depth (default 16)\n"
       "  --sensitivity_ut=S   µT per LSB instead of the datasheet's 0.15\n"
       "  --input_scale=U      generic: µT per input unit (100 for gauss)\n"
       "  --columns=X,Y,Z      field columns (default x,y,z, or mx,my,mz, mag_x,...)\n"
       "  --imu_column=NAME    a column naming each row's sensor; each is fitted on its own\n"
       "  --hofl_column=NAME   AK8963 overflow flag column (default: hofl or st2 if present)\n"
       "  --format=F           auto (by content, default), csv, motioncal, ulog\n"
       "  --topic=T            ULog topic (default sensor_mag, else sensor_combined)\n"
       "  --bad_rows=stop|skip a row that cannot be read: stop (default), or skip and count it\n"
       "  --accel_columns=A,B,C  accelerometer columns kept with the samples\n"
       "  --field_ut=F         local field in µT (radius of the reference sphere)\n"
       "  --location=LAT,LON[,ALT_M] --date=YYYY-MM-DD   the local field from WMM2025\n"
       "                       instead (the radius, and the field and dip gates)\n"
       "  --align=auto|on|off  the rotation to the accelerometer from still samples (exit 3\n"
       "                       if the turns cannot tell; auto: only a warning for a format's\n"
       "                       own accelerometer, MotionCal's or ULog's)\n"
       "  --model=M            full (default), diagonal, sphere, or auto\n"
       "  --loss=L             cauchy (default), huber, or none\n"
       "  --spacing_ut=D       keep a sample only farther than D µT from every kept one\n"
       "                       (default 0: every sample; live's rule)\n"
       "  --truth=PATH         synthetic truth file (synth --truth_output): also report errors\n"
       "                       against it\n"
       "  --json=PATH          write the calibration file ('-': stdout)\n"
       "  --header=PATH        write a C header for firmware (every sensor; µT input: float)\n"
       "  --report=PATH        write a self-contained HTML report with plots\n"
       "  --plots=DIR          write each IMU's SVG plots (imu0_raw.svg, ...) into DIR\n"
       "  --ardupilot=PATH     write ArduPilot compass parameters (.parm)\n"
       "  --px4=PATH           write PX4 CAL_MAG parameters (QGroundControl .params)\n"
       "  --compass_index=N    only compass N (1-3; PX4 1-4); default one per IMU\n"
       "  --threads=N          threads for the run (default 0: one per core)\n"
       "  quality gates (exit 4 when one fails; 0 turns a gate off):\n"
       "  --max_rms_percent=3  --min_coverage=0.5  --max_direction_error_deg=0.5\n"
       "  --field_range_ut=20,70  --max_offset_ut=400\n"
       "  with --location: --max_field_error_percent=15  --max_dip_error_deg=3\n"
       "  several files, or a directory of .csv files: one summary line each; output\n"
       "  paths then name a directory or contain {name} (the input's name)\n",
       RunFitCommand},

      {"apply", "apply --calibration=CAL.json [--output=OUT.csv] SAMPLES.csv",
       "add calibrated µT, |B| and a flag to every row",
       "  --calibration=PATH   the calibration file of `ironfit fit --json` (required)\n"
       "  --output=PATH        the CSV to write (default: stdout)\n"
       "  --columns, --imu_column, --hofl_column   as for fit (default: as in the calibration)\n"
       "  --max_flagged_percent=5  --max_rms_percent=3   exit 4 beyond either (rows written)\n"
       "  --threads=N          threads for the run (default 0: one per core)\n",
       RunApplyCommand},

      {"check", "check --calibration=CAL.json SAMPLES.csv",
       "judge a calibration on another recording of the sensor",
       "  --calibration=PATH   the calibration file of `ironfit fit --json` (required)\n"
       "  --columns, --imu_column, --hofl_column   as for fit (default: as in the calibration)\n"
       "  the quality gates of fit (exit 4 when one fails), on this recording's rows, and\n"
       "  --max_flagged_percent=5    rows the calibration's outlier rule may flag (apply too)\n"
       "  --threads=N          threads for the run (default 0: one per core)\n",
       RunCheckCommand},

      {"live", "live --port=/dev/ttyACM0 | --input=- | --connect=HOST:PORT [flags]",
       "calibrate while the device turns: a live view, done once the gates hold",
       "  --port=DEV --baud=115200   a serial port (a board printing MotionCal's Raw: lines\n"
       "                       or CSV rows)\n"
       "  --input=PATH         standard input ('-'), a FIFO or a file\n"
       "  --connect=HOST:PORT  a TCP stream (a board on Wi-Fi)\n"
       "  --settle_s=2         finish once every gate has held this long\n"
       "  --until=samples=N|seconds=N   finish there instead (exit 4 if a gate fails)\n"
       "  --spacing_ut=2       keep a sample only this far from every kept one (0: all)\n"
       "  --silence_s=5        a port or socket silent this long is a fault (exit 1)\n"
       "  --record=PATH        write every line received (for `ironfit fit PATH`)\n"
       "  --http=127.0.0.1:8090  serve the live page (projections, coverage, gates)\n"
       "  --send=motioncal     send the calibration to the board (MotionCal's packet)\n"
       "  the flags of fit: --sensor and the sensor flags, --format (auto, motioncal, csv),\n"
       "  --columns, --model, --loss, the quality gates, --json, --header, --report,\n"
       "  --plots, --ardupilot, --px4\n"
       "  Enter or Ctrl-C stops: a failing gate is named, and on a terminal it asks\n"
       "  before writing; without one it writes them and exits 4\n",
       RunLiveCommand},

      {"synth", "synth [flags] --output=SAMPLES.csv [--truth_output=TRUTH.json]", "",
       "  --samples=N  --field_ut=F (48)  --offset_ut=X,Y,Z  --noise_ut=S (0.3)  --seed=N\n"
       "  --axis_scales=A,B,C --rotation_deg=X,Y,Z   or   --soft_iron_matrix=9 numbers (A)\n"
       "  --coverage=full|hemisphere|band|cap|plane  --band_deg=35  --cap_deg=30\n"
       "  --outlier_fraction=F --outlier_min_ut=10 --outlier_max_ut=50\n"
       "  --sensor=ak8963|lis2mdl --asa=X,Y,Z --saturated_fraction=F   (raw counts)\n"
       "  --accel --misalignment_deg=X,Y,Z --inclination_deg=60 --accel_noise_g=0.005\n"
       "  --turns=free|y_in_meridian --location=LAT,LON --date=   (accelerometer columns)\n"
       "  --output=SAMPLES.csv (required)  --truth_output=TRUTH.json (for fit --truth)\n",
       RunSynthCommand},

      {"field", "field --location=LAT,LON[,ALT_M] [--date=YYYY-MM-DD] [--json=PATH]",
       "the Earth's field at a place and date (World Magnetic Model)",
       "  --location=LAT,LON[,ALT_M]  degrees north and east (south, west negative), metres\n"
       "                       above the WGS84 ellipsoid (required)\n"
       "  --date=YYYY-MM-DD    the model's date (default today, UTC); WMM2025 holds for\n"
       "                       2025.0-2030.0 (outside: a warning, values extrapolated)\n"
       "  --json=PATH          write model, date, valid, north/east/down/total_ut,\n"
       "                       inclination_deg, declination_deg ('-': stdout)\n",
       RunFieldCommand},

      {"sensors", "sensors", "list the sensors --sensor knows, with their ranges",
       "  (none: prints names, aliases, ranges with µT/LSB, output limits, overflow)\n",
       RunSensorsCommand},

      {"serve", "serve [--bind=127.0.0.1] [--port=8080] [--db=ironfit.db]",
       "the calibration service (HTTP, SQLite or PostgreSQL)",
       "  --bind=127.0.0.1     address to listen on (loopback by default)\n"
       "  --port=8080          TCP port (0: any free port, printed on stdout)\n"
       "  --db=ironfit.db      SQLite database of calibrations (WAL; made if missing), or\n"
       "                       postgresql://user@host:port/db (replicas share one history)\n"
       "  --threads=N          calibrations computed at once, each on one thread (default 0:\n"
       "                       one per core)\n"
       "  --max_connections=1024  connections open at once, idle ones too (503 beyond)\n"
       "  --head_timeout_s=10  the request line and headers must arrive in time (408)\n"
       "  --max_header_count=100 --max_header_bytes=32768  header limits (431 beyond)\n"
       "  --keep_alive_s=5     an idle kept-alive connection is closed after this long\n"
       "  --max_body_bytes=16777216 --max_samples=500000 --request_timeout_s=30\n"
       "                       limits (413 beyond the body and sample limits)\n"
       "  --min_free_mb=64     /healthz is 503 with less free space beside --db\n"
       "  --retention_days=0   delete calibrations and attempts older than this, at start and\n"
       "                       hourly (0: keep everything)\n"
       "  --store_failed_samples  keep a refused POST's samples with its attempt\n"
       "  the quality gates of fit apply to every request (a failing one: verdict fail)\n"
       "  routes: POST /v1/calibrations?device=SERIAL&<fit flags>  (body: samples CSV)\n"
       "          GET /v1/devices/SERIAL/calibration[s], /v1/devices/SERIAL/attempts,\n"
       "          /v1/calibrations/ID[?format=json|header|csv|html|parm|params]\n"
       "          GET /healthz, /metrics; the access log goes to stderr (glog)\n",
       RunServeCommand},
  };
  return table;
}

}  // namespace ironfit
