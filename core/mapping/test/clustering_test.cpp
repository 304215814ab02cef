#include "core/mapping/clustering.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace rfgrasp::mapping::detail {
namespace {

// Random voxel sets of several densities: the grid union-find and PCL's kd-tree Euclidean
// clustering must give exactly the same clusters.
TEST(ClusteringTest, VoxelGridEqualsPclEuclidean) {
  std::mt19937_64 rng(7);
  const Eigen::Vector3i size(30, 25, 20);
  const double h = 0.01;
  for (double density : {0.02, 0.08, 0.2}) {
    for (double tol : {1.05, 1.5, 1.8}) {
      std::set<std::tuple<int, int, int>> seen;
      std::vector<Eigen::Vector3i> cells;
      std::vector<Eigen::Vector3f> points;
      std::bernoulli_distribution keep(density);
      for (int k = 0; k < size.z(); ++k)
        for (int j = 0; j < size.y(); ++j)
          for (int i = 0; i < size.x(); ++i)
            if (keep(rng)) {
              cells.emplace_back(i, j, k);
              points.emplace_back((i + 0.5f) * h, (j + 0.5f) * h, (k + 0.5f) * h);
            }
      const auto a = voxelClusters(cells, size, tol, 3);
      const auto b = euclideanClusters(points, tol * h, 3);
      ASSERT_EQ(a.size(), b.size()) << "density " << density << " tol " << tol;
      for (std::size_t c = 0; c < a.size(); ++c) EXPECT_EQ(a[c], b[c]);
    }
  }
}

TEST(ClusteringTest, SeparatesAndOrdersBySize) {
  const Eigen::Vector3i size(10, 10, 10);
  std::vector<Eigen::Vector3i> cells{{0, 0, 0},
                                     {1, 0, 0},
                                     {2, 1, 0},  // edge-connected: one
                                     {6, 6, 6},
                                     {7, 7, 7}};  // corner only: two
  const auto c = voxelClusters(cells, size, 1.5, 1);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(voxelClusters(cells, size, 1.8, 1).size(), 2u);  // corners join at 1.8
  EXPECT_EQ(voxelClusters(cells, size, 1.5, 2).size(), 1u);  // min size drops singles
  EXPECT_TRUE(voxelClusters({}, size, 1.5, 1).empty());
}

}  // namespace
}  // namespace rfgrasp::mapping::detail
