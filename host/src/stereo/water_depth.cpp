// Depth below the surface from a pressure sensor (aquavis/depth.hpp).
#include <cmath>
#include <string>

#include "aquavis/depth.hpp"
#include "aquavis/error.hpp"

namespace aquavis {

double depth_from_pressure(double pressure_pa, const WaterParams& water) {
  const auto fail = [](const std::string& what) { throw Error(ErrorKind::invalid_argument, "depth from pressure: " + what); };
  if (!std::isfinite(pressure_pa) || pressure_pa < 0)
    fail("the pressure must be finite and >= 0 Pa (absolute), got " + std::to_string(pressure_pa));
  if (!std::isfinite(water.atmospheric_pressure) || water.atmospheric_pressure < 0)
    fail("the atmospheric pressure must be finite and >= 0 Pa, got " + std::to_string(water.atmospheric_pressure));
  if (!std::isfinite(water.density) || !(water.density > 0))
    fail("the water density must be finite and positive (kg/m^3), got " + std::to_string(water.density));
  if (!std::isfinite(water.gravity) || !(water.gravity > 0))
    fail("gravity must be finite and positive (m/s^2), got " + std::to_string(water.gravity));
  return (pressure_pa - water.atmospheric_pressure) / (water.density * water.gravity);
}

}  // namespace aquavis
