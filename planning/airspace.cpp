// Airspace: obstacle distances in closed form and the reservations' swept volumes as polylines with a radius.
#include "planning/airspace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace ftasim::planning {

namespace {

// Distance from p to the segment ab.
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + u * ab)).norm();
}

// Signed distance to an axis-aligned box of half-extents h centred at the origin.
double box_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h) {
  const Eigen::Vector3d d = q.cwiseAbs() - h;
  const double outside = d.cwiseMax(0.0).norm();
  const double inside = std::min(d.maxCoeff(), 0.0);
  return outside + inside;
}

}  // namespace

double obstacle_distance_m(const scenario::Obstacle& o, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c(o.centre_m[0], o.centre_m[1], o.centre_m[2]);
  const Eigen::Vector3d q = p - c;
  if (o.shape == scenario::ObstacleShape::Box) {
    const double yaw = o.yaw_deg * std::numbers::pi / 180.0;
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const Eigen::Vector3d local(cy * q.x() + sy * q.y(), -sy * q.x() + cy * q.y(), q.z());  // R^T q
    return box_distance(local, 0.5 * Eigen::Vector3d(o.size_m[0], o.size_m[1], o.size_m[2]));
  }
  // A vertical cylinder: a box in (radial, axial) distance.
  const double radial = std::hypot(q.x(), q.y()) - o.radius_m;
  const double axial = std::abs(q.z()) - 0.5 * o.height_m;
  const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return outside + std::min(std::max(radial, axial), 0.0);
}

Airspace::Airspace(std::vector<scenario::Obstacle> obstacles, Eigen::Vector3d bounds_min_m, Eigen::Vector3d bounds_max_m)
    : obstacles_(std::move(obstacles)), lo_(bounds_min_m), hi_(bounds_max_m) {}

void Airspace::reserve(Reservation r) {
  Box b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
        Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
  for (const Eigen::Vector3d& c : r.centres) b.lo = b.lo.cwiseMin(c), b.hi = b.hi.cwiseMax(c);
  b.lo.array() -= r.radius_m;
  b.hi.array() += r.radius_m;
  reservations_.push_back(std::move(r));
  boxes_.push_back(b);
}

double Airspace::static_distance_m(const Eigen::Vector3d& p) const {
  double d = p.z();  // the ground
  for (const scenario::Obstacle& o : obstacles_) d = std::min(d, obstacle_distance_m(o, p));
  return d;
}

bool Airspace::overlaps(const Reservation& r, const Window& w) const {
  if (w.ignores(r.owner)) return false;
  return r.begin_s <= w.end_s && w.begin_s <= r.end_s;
}

double Airspace::reservation_distance_m(const Reservation& r, const Eigen::Vector3d& p) const {
  double d = std::numeric_limits<double>::infinity();
  if (r.centres.size() == 1) d = (p - r.centres[0]).norm();
  for (std::size_t i = 0; i + 1 < r.centres.size(); ++i) d = std::min(d, segment_distance(p, r.centres[i], r.centres[i + 1]));
  return d - r.radius_m;
}

bool Airspace::free(const Eigen::Vector3d& p, double radius_m, double clearance_m, const Window& window) const {
  const double keep = radius_m + clearance_m;
  if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return false;
  if (static_distance_m(p) < keep) return false;
  for (std::size_t i = 0; i < reservations_.size(); ++i) {
    const Reservation& r = reservations_[i];
    if (!overlaps(r, window)) continue;
    const Box& b = boxes_[i];
    if ((p.array() < b.lo.array() - keep).any() || (p.array() > b.hi.array() + keep).any()) continue;
    if (reservation_distance_m(r, p) < keep) return false;
  }
  return true;
}

std::vector<int> Airspace::blocking(const Eigen::Vector3d& p, double radius_m, double clearance_m,
                                    const Window& window) const {
  std::vector<int> out;
  const double keep = radius_m + clearance_m;
  for (std::size_t i = 0; i < reservations_.size(); ++i)
    if (overlaps(reservations_[i], window) && reservation_distance_m(reservations_[i], p) < keep)
      out.push_back(static_cast<int>(i));
  return out;
}

}  // namespace ftasim::planning
