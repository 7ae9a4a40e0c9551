// coal's C++ library timed on the pair queries of benches/collision.rs's `pair` group
// (hull_box, hull_hull): the same hull (a mesh's convex hull, built by coal with qhull
// and its vertex neighbours: BVHModel::buildConvexHull(true, "Qt"), as the coal
// fixtures of tests/fixtures/generate_coal.py build them), the same box, the same 256
// poses in the same order (`pair_path` there), queried one after the other in a loop.
//
//   warm: one DistanceRequest for the whole sequence with
//         gjk_initial_guess = CachedGuess, so coal::distance carries its GJK guess and
//         its support-function hints (cached_gjk_guess, cached_support_func_guess) from
//         each query to the next, as a careful user of coal does;
//   cold: a fresh DistanceRequest per query (coal's default initial guess).
//
// Each figure is the nanoseconds per query, best of 5 rounds of 200 passes over the
// 256 poses (51,200 queries per round). GJK tolerance: argv[2] (default coal's own,
// 1e-6; the coal fixtures use 1e-10).
//
// usage: coal_bench MESH_FILE [GJK_TOLERANCE]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <coal/BVH/BVH_model.h>
#include <coal/distance.h>
#include <coal/mesh_loader/loader.h>
#include <coal/shape/geometric_shapes.h>

using coal::Transform3s;
using coal::Vec3s;

static Transform3s pose_a(int k, int n) {
  const double s = double(k) / double(n) * 2.0 * M_PI;
  // nalgebra's Rotation3::from_euler_angles(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)
  const double roll = 0.3 * s, pitch = 0.2 * std::sin(s), yaw = s;
  coal::Matrix3s r =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return Transform3s(r, Vec3s(0.25 * std::cos(s), 0.25 * std::sin(s), 0.3));
}

struct Path {
  std::vector<Transform3s> a, b;
};

static double time_ns(const coal::CollisionGeometry* ga,
                      const coal::CollisionGeometry* gb, const Path& path,
                      bool warm, double tol, double* checksum) {
  const int passes = 200;
  const size_t n = path.a.size();
  double best = 1e300;
  for (int round = 0; round < 5; ++round) {
    coal::DistanceRequest req;
    req.gjk_tolerance = tol;
    if (warm) req.gjk_initial_guess = coal::GJKInitialGuess::CachedGuess;
    coal::DistanceResult res;
    double sum = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    size_t k = 0;
    for (int p = 0; p < passes; ++p) {
      for (size_t i = 0; i < n; ++i) {
        k = (k + 1) % n;
        res.clear();
        if (warm) {
          sum += coal::distance(ga, path.a[k], gb, path.b[k], req, res);
        } else {
          coal::DistanceRequest fresh;
          fresh.gjk_tolerance = tol;
          sum += coal::distance(ga, path.a[k], gb, path.b[k], fresh, res);
        }
      }
    }
    auto t1 = std::chrono::steady_clock::now();
    double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() /
                double(passes * n);
    if (ns < best) best = ns;
    *checksum = sum / double(passes * n);
  }
  return best;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH_FILE [GJK_TOLERANCE]\n", argv[0]);
    return 2;
  }
  const double tol = argc > 2 ? std::atof(argv[2]) : coal::GJK_DEFAULT_TOLERANCE;
  coal::MeshLoader loader;
  coal::BVHModelPtr_t mesh = loader.load(argv[1], Vec3s::Ones());
  if (!mesh->buildConvexHull(true, "Qt")) {
    std::fprintf(stderr, "buildConvexHull failed\n");
    return 1;
  }
  std::shared_ptr<coal::ConvexBase> hull = mesh->convex;
  hull->computeLocalAABB();
  coal::Box box(0.3, 0.2, 0.1);
  box.computeLocalAABB();
  const int n = 256;
  Path boxed, shifted;
  for (int k = 0; k < n; ++k) {
    Transform3s a = pose_a(k, n);
    Transform3s b(Vec3s(0.0, 0.0, -0.05));
    boxed.a.push_back(a);
    boxed.b.push_back(b);
    shifted.a.push_back(a);
    shifted.b.push_back(b * Transform3s(Vec3s(0.0, 0.0, -0.15)));
  }
  std::printf("hull_vertices %u\n", hull->num_points);
  std::printf("gjk_tolerance %g\n", tol);
  double c = 0.0;
  std::printf("hull_box_warm_ns %.2f\n", time_ns(hull.get(), &box, boxed, true, tol, &c));
  std::printf("hull_box_mean_distance %.9f\n", c);
  std::printf("hull_box_cold_ns %.2f\n", time_ns(hull.get(), &box, boxed, false, tol, &c));
  std::printf("hull_hull_warm_ns %.2f\n",
              time_ns(hull.get(), hull.get(), shifted, true, tol, &c));
  std::printf("hull_hull_mean_distance %.9f\n", c);
  std::printf("hull_hull_cold_ns %.2f\n",
              time_ns(hull.get(), hull.get(), shifted, false, tol, &c));
  return 0;
}
