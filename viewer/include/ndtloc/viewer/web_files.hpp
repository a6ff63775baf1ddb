// The page's files, built into the binary from viewer/web/ (viewer/CMakeLists.txt embeds them).
#pragma once

#include <span>
#include <string_view>

namespace ndtloc::viewer {

struct WebFile {
  std::string_view path;          // "/index.html", "/viewer.js", ...
  std::string_view content_type;
  std::string_view bytes;
};
std::span<const WebFile> web_files();

}  // namespace ndtloc::viewer
