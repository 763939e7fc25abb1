// Numbers as text for messages and reports, the same on every standard library.
#pragma once

#include <cstdio>
#include <string>

namespace armscye {

/// Fixed-point text of v with `decimals` digits after the point ("%.*f").
inline std::string fixedText(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace armscye
