// Comma-separated numbers of a command-line option ("4,2,1", "x,y,radius"), with errors naming it.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ndtloc::tools {

// `count` > 0: exactly that many. Throws std::invalid_argument naming the option and the item.
inline std::vector<double> parse_number_list(const std::string& option, const std::string& s, std::size_t count = 0) {
  std::vector<double> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw std::invalid_argument(option + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (count > 0 && out.size() != count)
    throw std::invalid_argument(option + " needs " + std::to_string(count) + " comma-separated numbers");
  return out;
}

}  // namespace ndtloc::tools
