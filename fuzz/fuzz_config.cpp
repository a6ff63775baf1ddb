// Text files a user writes: the daemon's YAML configuration, ROS 2 parameter files (the nodes' and
// robot_localization's), URDF robot descriptions, Velodyne calibration (YAML and VeloView XML),
// trajectories (TUM), the odometry / IMU CSVs and map_server occupancy maps (a YAML and its PGM, split
// at the input's first NUL byte). The first byte picks which.
#include <algorithm>
#include <filesystem>

#include "fuzz_support.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/core/occupancy_grid.hpp"
#include "ndtloc/io/occupancy_map.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/runtime/ros_parameters.hpp"
#include "ndtloc/runtime/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace ndtloc;
  const auto rest = fuzz::bytes(data + 1, size - 1);
  switch (data[0] % 10) {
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
    case 9: {
      // A folder of this process's own: the YAML names its image, map.pgm, beside it.
      static const std::string dir = [] {
        const std::string d = fuzz::as_file({}, "_map");
        std::filesystem::remove(d);
        std::filesystem::create_directories(d);
        return d;
      }();
      const auto* nul = std::find(data + 1, data + size, std::uint8_t{0});
      fuzz::write_file(dir + "/map.yaml", fuzz::bytes(data + 1, static_cast<std::size_t>(nul - data - 1)));
      fuzz::write_file(dir + "/map.pgm", nul == data + size ? fuzz::bytes(nul, 0) : fuzz::bytes(nul + 1, static_cast<std::size_t>(data + size - nul - 1)));
      fuzz::refuses_or_reads([&] { (void)ndtloc::occupied_surface_points(io::read_occupancy_map(dir + "/map.yaml").grid); });
      break;
    }
    case 8: {
      const std::string path = fuzz::as_file(rest, ".csv");
      fuzz::refuses_or_reads([&] { (void)io::read_imu_samples(path); });
      fuzz::refuses_or_reads([&] { (void)io::read_gnss_csv(path); });
      break;
    }
    default:
      break;
  }
  return 0;
}
