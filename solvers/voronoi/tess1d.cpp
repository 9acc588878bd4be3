// The 1D "Voronoi mesh": moving Lagrangian intervals. Cell i is the segment between the midpoints to
// its left and right neighbours (Springel 2010 §2 in one dimension); faces are those midpoints. Walls
// are faces on the box ends against the mirror image of the end cell; a periodic box has one face
// between the last cell and the image of the first one shifted by +L.
#include <algorithm>
#include <numeric>

#include "problems/vocabulary/errors.hpp"
#include "solvers/voronoi/mesh.hpp"

namespace hb::voronoi {

namespace {

class Tessellator1D final : public Tessellator {
 public:
  explicit Tessellator1D(const Scene& scene) : scene_(scene), transforms_(boundary_transforms(scene)) {}

  void build(const std::vector<Vec3>& r, Mesh& m) override {
    const int n = int(r.size());
    const double lo = scene_.box.lo[0], hi = scene_.box.hi[0], L = hi - lo;
    const bool periodic = scene_.boundary[0].periodic();
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0);
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return r[a][0] < r[b][0]; });
    m.dim = 1;
    m.transforms = transforms_;
    m.volume.assign(n, 0.0);
    m.centroid.assign(n, Vec3{0, 0, 0});
    m.max_face_angle.assign(n, 0.0);
    m.faces.clear();
    m.faces.reserve(n + 1);
    m.ghosts = periodic ? 2 : 2;
    m.triangulation_bytes = order_.capacity() * sizeof(int);
    auto x_of = [&](int k) { return r[order_[k]][0]; };
    const int t_lo = transform_index(1, {-1, 0, 0}), t_hi = transform_index(1, {1, 0, 0});
    for (int k = 0; k < n; ++k) {
      double left, right;
      if (k > 0)
        left = 0.5 * (x_of(k - 1) + x_of(k));
      else
        left = periodic ? 0.5 * ((x_of(n - 1) - L) + x_of(0)) : lo;
      if (k < n - 1)
        right = 0.5 * (x_of(k) + x_of(k + 1));
      else
        right = periodic ? 0.5 * (x_of(n - 1) + (x_of(0) + L)) : hi;
      const int i = order_[k];
      const double V = right - left;
      if (!(V > 0)) fail_cell_volume(i, r[i], V);
      m.volume[i] = V;
      m.centroid[i] = {0.5 * (left + right), 0, 0};
    }
    if (!periodic) {
      Face f;
      f.a = f.b = order_[0];
      f.t = t_lo;
      f.area = 1;
      f.centroid = {lo, 0, 0};
      f.normal = {-1, 0, 0};
      m.faces.push_back(f);
    }
    for (int k = 0; k + 1 < n; ++k) {
      Face f;
      f.a = order_[k];
      f.b = order_[k + 1];
      f.area = 1;
      f.centroid = {0.5 * (x_of(k) + x_of(k + 1)), 0, 0};
      f.normal = {1, 0, 0};
      m.faces.push_back(f);
    }
    Face f;
    f.a = order_[n - 1];
    f.b = periodic ? order_[0] : order_[n - 1];
    f.t = t_hi;
    f.area = 1;
    f.centroid = {periodic ? 0.5 * (x_of(n - 1) + x_of(0) + L) : hi, 0, 0};
    f.normal = {1, 0, 0};
    m.faces.push_back(f);
    m.build_cell_lists();
  }

 private:
  Scene scene_;
  std::vector<GhostTransform> transforms_;
  std::vector<int> order_;
};

}  // namespace

std::unique_ptr<Tessellator> make_tessellator_1d(const Scene& scene) { return std::make_unique<Tessellator1D>(scene); }

void fail_cell_volume(int i, const Vec3& r, double V) {
  FailureInfo f;
  f.element = i;
  f.position = r;
  f.quantity = "cell_volume";
  f.value = V;
  throw NumericalFailure(f);
}

}  // namespace hb::voronoi
