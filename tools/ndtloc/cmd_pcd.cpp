// `ndtloc pcd info` and `ndtloc pcd convert`.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "json.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::tools {
namespace {

void print_info_json(const std::string& path, const io::PcdHeader& h, std::size_t nan_points, const Bounds& b) {
  Json j;
  j.begin_object()
      .field("file", path)
      .field("version", h.version)
      .field("points", h.points)
      .field("width", h.width)
      .field("height", h.height)
      .field("data", io::to_string(h.data));
  j.key("fields").begin_array();
  for (const Field& f : h.fields) {
    const char type[2] = {io::pcd_type_letter(f.type), 0};
    j.begin_object()
        .field("name", f.name)
        .field("size", size_of(f.type))
        .field("type", type)
        .field("count", f.count)
        .end_object();
  }
  j.end_array();
  j.key("viewpoint").begin_object().key("origin").begin_array();
  for (double v : h.viewpoint.origin) j.value(v);
  j.end_array().key("orientation").begin_array();
  for (double v : h.viewpoint.orientation) j.value(v);
  j.end_array().end_object();
  j.field("nan_points", nan_points);
  j.key("bbox");
  if (b.valid) {
    j.begin_object().key("min").begin_array();
    for (double v : b.min) j.value(v);
    j.end_array().key("max").begin_array();
    for (double v : b.max) j.value(v);
    j.end_array().end_object();
  } else {
    j.null();
  }
  j.end_object();
  std::printf("%s\n", j.str().c_str());
}

void print_info_text(const std::string& path, const io::PcdHeader& h, std::size_t nan_points, const Bounds& b) {
  std::printf("file        %s\n", path.c_str());
  std::printf("version     %s\n", h.version.c_str());
  std::printf("data        %s\n", std::string(io::to_string(h.data)).c_str());
  std::printf("points      %zu (width %zu, height %zu%s)\n", h.points, h.width, h.height,
              h.height > 1 ? ", organized" : "");
  std::printf("fields      ");
  for (const Field& f : h.fields)
    std::printf("%s:%c%zu%s ", f.name.c_str(), io::pcd_type_letter(f.type), size_of(f.type),
                f.count > 1 ? ("x" + std::to_string(f.count)).c_str() : "");
  std::printf("\n");
  const auto& o = h.viewpoint.origin;
  const auto& q = h.viewpoint.orientation;
  std::printf("viewpoint   origin (%g, %g, %g), orientation wxyz (%g, %g, %g, %g)%s\n", o[0], o[1], o[2], q[0], q[1],
              q[2], q[3], h.has_viewpoint ? "" : " [not in file]");
  std::printf("non-finite  %zu points\n", nan_points);
  if (b.valid)
    std::printf("bbox        min (%.4f, %.4f, %.4f) max (%.4f, %.4f, %.4f)\n", b.min[0], b.min[1], b.min[2], b.max[0],
                b.max[1], b.max[2]);
  else
    std::printf("bbox        none (no finite x/y/z)\n");
}

}  // namespace

void add_pcd_commands(CLI::App& app) {
  CLI::App* pcd = app.add_subcommand("pcd", "Inspect and convert PCD files");
  pcd->require_subcommand(1);

  struct InfoArgs {
    std::string file;
    bool json = false;
    int threads = 0;
  };
  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = pcd->add_subcommand("info", "Header facts, non-finite points and bounding box of a PCD file");
  info->add_option("file", info_args->file, "PCD file")->required();
  info->add_flag("--json", info_args->json, "Print one JSON object");
  info->add_option("--threads", info_args->threads, "Threads (0: all cores)");
  info->callback([info_args] {
    io::PcdHeader header;
    const PointCloud cloud = io::read_pcd(info_args->file, {io::NonFinite::Keep, info_args->threads}, &header);
    const std::size_t nan_points = count_non_finite(cloud);
    const Bounds bounds = finite_bounds(cloud);
    if (info_args->json)
      print_info_json(info_args->file, header, nan_points, bounds);
    else
      print_info_text(info_args->file, header, nan_points, bounds);
  });

  struct ConvertArgs {
    std::string in, out, data;
    bool drop_non_finite = false;
    int threads = 0;
  };
  auto conv = std::make_shared<ConvertArgs>();
  CLI::App* convert = pcd->add_subcommand("convert", "Rewrite a PCD file in another DATA encoding, keeping every field");
  convert->add_option("in", conv->in, "input PCD")->required();
  convert->add_option("out", conv->out, "output PCD")->required();
  convert->add_option("--data", conv->data, "output encoding")
      ->required()
      ->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}));
  convert->add_flag("--drop-non-finite", conv->drop_non_finite, "Drop points with NaN/Inf x, y or z");
  convert->add_option("--threads", conv->threads, "Threads (0: all cores)");
  convert->callback([conv] {
    const io::PcdReadOptions options{conv->drop_non_finite ? io::NonFinite::Drop : io::NonFinite::Keep, conv->threads};
    io::PcdHeader header;
    const PointCloud cloud = io::read_pcd(conv->in, options, &header);
    io::write_pcd(conv->out, cloud, *io::parse_pcd_data(conv->data), conv->threads);
    std::fprintf(stderr, "%s (%s, %zu points) -> %s (%s, %zu points)\n", conv->in.c_str(),
                 std::string(io::to_string(header.data)).c_str(), header.points, conv->out.c_str(), conv->data.c_str(),
                 cloud.size());
  });
}

}  // namespace ndtloc::tools
