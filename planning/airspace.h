// Airspace: what a planned transfer must keep clear of — the ground, the field's obstacles and the volumes other bodies have reserved over time windows.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "engine/scenario.h"

namespace ftasim::planning {

// Signed distance from p to the obstacle's surface (negative inside): exact for both shapes.
double obstacle_distance_m(const scenario::Obstacle& obstacle, const Eigen::Vector3d& p);

// A volume one body holds over [begin_s, end_s]: every point within radius_m of the polyline
// through `centres` (one centre: a sphere; a flown transfer: its centres sampled along the
// flown curve, so the polyline is its swept volume up to the sampling's chord error, which the
// clearance covers). `owner` names the body, whose own reservations do not block it.
struct Reservation {
  int owner = -1;
  double begin_s = 0.0, end_s = 0.0;
  double radius_m = 0.0;
  std::vector<Eigen::Vector3d> centres;
};

// The time window [begin_s, end_s] of a query and whose reservations it ignores: owners
// ignore_first .. ignore_first + ignore_count - 1 (its own; a group's, which are its modules'
// consecutive ids; for a final approach the whole group it joins).
struct Window {
  double begin_s = 0.0, end_s = 0.0;
  int ignore_first = -1;
  int ignore_count = 0;
  bool ignores(int owner) const { return owner >= ignore_first && owner - ignore_first < ignore_count; }
};

class Airspace {
 public:
  // The ground is the plane z = 0; every point must also lie inside `bounds` (min, max corner).
  Airspace(std::vector<scenario::Obstacle> obstacles, Eigen::Vector3d bounds_min_m, Eigen::Vector3d bounds_max_m);

  void reserve(Reservation r);
  // Ends reservation i at end_s (a provisional one, reserved until further notice, once its
  // body is known to leave).
  void end_reservation(std::size_t i, double end_s) { reservations_[i].end_s = end_s; }
  const std::vector<Reservation>& reservations() const { return reservations_; }
  const std::vector<scenario::Obstacle>& obstacles() const { return obstacles_; }
  const Eigen::Vector3d& bounds_min_m() const { return lo_; }
  const Eigen::Vector3d& bounds_max_m() const { return hi_; }

  // The nearest distance from p to the ground and the obstacles (signed: negative inside).
  double static_distance_m(const Eigen::Vector3d& p) const;
  // Whether a sphere of radius_m at p keeps `clearance_m` from the ground, the obstacles and
  // every reservation that overlaps the window in time and is not ignored by it (a reservation's
  // own radius counted), inside the bounds. Thread-safe (reads only).
  bool free(const Eigen::Vector3d& p, double radius_m, double clearance_m, const Window& window) const;
  // The reservations that overlap the window and would block a sphere at p (indices, in order).
  std::vector<int> blocking(const Eigen::Vector3d& p, double radius_m, double clearance_m, const Window& window) const;
  // The distance from p to reservation r's volume (its centres' polyline less its radius).
  double reservation_distance_m(const Reservation& r, const Eigen::Vector3d& p) const;

 private:
  struct Box {  // a reservation's bounding box, grown by its radius
    Eigen::Vector3d lo, hi;
  };
  bool overlaps(const Reservation& r, const Window& w) const;

  std::vector<scenario::Obstacle> obstacles_;
  Eigen::Vector3d lo_, hi_;
  std::vector<Reservation> reservations_;
  std::vector<Box> boxes_;
};

}  // namespace ftasim::planning
