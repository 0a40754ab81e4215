// Axis-aligned boxes in pixel coordinates: (x, y) is the top-left corner, 0-based; w, h in pixels.
#pragma once

namespace aquavis {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;
  double area() const { return w > 0 && h > 0 ? w * h : 0.0; }
  double cx() const { return x + w / 2; }
  double cy() const { return y + h / 2; }
  bool operator==(const Box&) const = default;
};

inline double iou(const Box& a, const Box& b) {
  const double x0 = a.x > b.x ? a.x : b.x, y0 = a.y > b.y ? a.y : b.y;
  const double x1 = (a.x + a.w) < (b.x + b.w) ? a.x + a.w : b.x + b.w;
  const double y1 = (a.y + a.h) < (b.y + b.h) ? a.y + a.h : b.y + b.h;
  const double inter = (x1 > x0 && y1 > y0) ? (x1 - x0) * (y1 - y0) : 0.0;
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace aquavis
