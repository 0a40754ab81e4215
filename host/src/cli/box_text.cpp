#include "box_text.hpp"

#include <sstream>
#include <stdexcept>
#include <vector>

#include "aquavis/error.hpp"

namespace aquavis::cli {

Box parse_box(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw Error(ErrorKind::invalid_argument, "--init: '" + part + "' is not a number (expected X,Y,W,H)");
    }
  }
  if (v.size() != 4) throw Error(ErrorKind::invalid_argument, "--init takes four numbers X,Y,W,H, got '" + text + "'");
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace aquavis::cli
