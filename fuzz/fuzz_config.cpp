// Text files a user writes: the daemon's YAML configuration, ROS 2 parameter files (the nodes' and
// robot_localization's), URDF robot descriptions, Velodyne calibration (YAML and VeloView XML),
// trajectories (TUM) and the odometry / IMU CSVs. The first byte picks which.
#include "fuzz_support.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/runtime/ros_parameters.hpp"
#include "ndtloc/runtime/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace ndtloc;
  const auto rest = fuzz::bytes(data + 1, size - 1);
  switch (data[0] % 9) {
    case 0: {
      const std::string path = fuzz::as_file(rest, ".yaml");
      fuzz::refuses_or_reads([&] { (void)runtime::read_run_config(path, false); });
      break;
    }
    case 1: {
      const std::string path = fuzz::as_file(rest, ".param.yaml");
      fuzz::refuses_or_reads([&] {
        for (const auto& node : runtime::RosParameters::nodes(path)) (void)runtime::RosParameters(path, node);
      });
      break;
    }
    case 2: {
      const std::string path = fuzz::as_file(rest, ".param.yaml");
      fuzz::refuses_or_reads([&] { (void)runtime::read_fusion_parameter_file(path); });
      break;
    }
    case 3:
      fuzz::refuses_or_reads([&] { (void)io::fixed_joints(io::parse_urdf(fuzz::text(data + 1, size - 1), "fuzz.urdf")); });
      break;
    case 4: {
      const std::string path = fuzz::as_file(rest, ".yaml");
      fuzz::refuses_or_reads([&] { (void)drivers::read_velodyne_calibration(path, drivers::VelodyneModel::HDL64E_S3); });
      break;
    }
    case 5: {
      const std::string path = fuzz::as_file(rest, ".xml");
      fuzz::refuses_or_reads([&] { (void)drivers::read_velodyne_calibration(path, drivers::VelodyneModel::VLS128); });
      break;
    }
    case 6: {
      const std::string path = fuzz::as_file(rest, ".tum");
      fuzz::refuses_or_reads([&] { (void)io::read_tum(path); });
      break;
    }
    case 7: {
      const std::string path = fuzz::as_file(rest, ".csv");
      fuzz::refuses_or_reads([&] { (void)io::read_odometry_samples(path); });
      break;
    }
    default: {
      const std::string path = fuzz::as_file(rest, ".csv");
      fuzz::refuses_or_reads([&] { (void)io::read_imu_samples(path); });
      fuzz::refuses_or_reads([&] { (void)io::read_gnss_csv(path); });
      break;
    }
  }
  return 0;
}
