#pragma once
// CIEDE2000 colour difference (Sharma, Wu & Dalal 2005, "The CIEDE2000 color-difference formula:
// implementation notes") between two 8-bit sRGB colours, through CIE XYZ (D65) and CIELAB.
#include <array>
#include <cmath>

namespace veritas::test {

using Lab = std::array<double, 3>;

inline Lab srgb8_to_lab(int r8, int g8, int b8) {
  const auto lin = [](int v8) {
    const double v = v8 / 255.0;
    return v < 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double r = lin(r8), g = lin(g8), b = lin(b8);
  // IEC 61966-2-1 sRGB to XYZ, D65 white (0.95047, 1, 1.08883).
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  const auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
  return {116.0 * f(y) - 16.0, 500.0 * (f(x) - f(y)), 200.0 * (f(y) - f(z))};
}

inline double ciede2000(const Lab& p, const Lab& q) {
  constexpr double kPi = 3.14159265358979323846;
  const auto deg = [&](double rad) { return rad * 180.0 / kPi; };
  const auto rad = [&](double d) { return d * kPi / 180.0; };
  const double c1 = std::hypot(p[1], p[2]), c2 = std::hypot(q[1], q[2]);
  const double cbar7 = std::pow(0.5 * (c1 + c2), 7.0);
  const double g = 0.5 * (1.0 - std::sqrt(cbar7 / (cbar7 + std::pow(25.0, 7.0))));
  const double a1 = (1.0 + g) * p[1], a2 = (1.0 + g) * q[1];
  const double cp1 = std::hypot(a1, p[2]), cp2 = std::hypot(a2, q[2]);
  const auto hue = [&](double b, double a) {
    if (a == 0.0 && b == 0.0) return 0.0;
    double h = deg(std::atan2(b, a));
    return h < 0.0 ? h + 360.0 : h;
  };
  const double h1 = hue(p[2], a1), h2 = hue(q[2], a2);
  const double dl = q[0] - p[0], dc = cp2 - cp1;
  double dh = 0.0;
  if (cp1 * cp2 != 0.0) {
    dh = h2 - h1;
    if (dh > 180.0) dh -= 360.0;
    else if (dh < -180.0) dh += 360.0;
  }
  const double dhh = 2.0 * std::sqrt(cp1 * cp2) * std::sin(rad(dh / 2.0));
  const double lbar = 0.5 * (p[0] + q[0]), cbar = 0.5 * (cp1 + cp2);
  double hbar = h1 + h2;
  if (cp1 * cp2 != 0.0) {
    if (std::fabs(h1 - h2) <= 180.0) hbar = 0.5 * (h1 + h2);
    else hbar = (h1 + h2 < 360.0) ? 0.5 * (h1 + h2 + 360.0) : 0.5 * (h1 + h2 - 360.0);
  }
  const double t = 1.0 - 0.17 * std::cos(rad(hbar - 30.0)) + 0.24 * std::cos(rad(2.0 * hbar)) +
                   0.32 * std::cos(rad(3.0 * hbar + 6.0)) - 0.20 * std::cos(rad(4.0 * hbar - 63.0));
  const double dtheta = 30.0 * std::exp(-std::pow((hbar - 275.0) / 25.0, 2.0));
  const double cbar7p = std::pow(cbar, 7.0);
  const double rc = 2.0 * std::sqrt(cbar7p / (cbar7p + std::pow(25.0, 7.0)));
  const double sl = 1.0 + 0.015 * std::pow(lbar - 50.0, 2.0) / std::sqrt(20.0 + std::pow(lbar - 50.0, 2.0));
  const double sc = 1.0 + 0.045 * cbar, sh = 1.0 + 0.015 * cbar * t;
  const double rt = -std::sin(rad(2.0 * dtheta)) * rc;
  return std::sqrt(std::pow(dl / sl, 2.0) + std::pow(dc / sc, 2.0) + std::pow(dhh / sh, 2.0) + rt * (dc / sc) * (dhh / sh));
}

}  // namespace veritas::test
