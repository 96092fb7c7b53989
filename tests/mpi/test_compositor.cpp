// The sort-last compositor against a direct-send reference and a closed form, on synthetic
// layered images: run under `mpirun -np P` (ctest label "mpi", P = 1..5). Exit 0 when every
// check passes on rank 0; every rank reaches the same collectives, so a failure never hangs.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <numeric>
#include <random>

#include <mpi.h>

#include "mpi/compositor.h"

namespace {

int failures = 0;
void check(bool ok, const char* what, double value = 0.0) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "test_compositor: FAILED: %s (%.9g)\n", what, value);
  }
}

// A layer of premultiplied pixels (colour <= alpha), different on every rank.
vr::Image random_layer(int w, int h, int rank) {
  std::mt19937 rng(1234u + unsigned(rank));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  vr::Image img(w, h);
  for (auto& p : img.pixels) {
    const float a = u(rng) < 0.2f ? 0.0f : u(rng);  // some empty pixels, as outside a brick
    p = {a * u(rng), a * u(rng), a * u(rng), a};
  }
  return img;
}

double max_diff(const vr::Image& a, const vr::Image& b) {
  double m = a.pixels.size() == b.pixels.size() ? 0.0 : 1e30;
  for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) m = std::max(m, double(std::abs(a.pixels[i][c] - b.pixels[i][c])));
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int P = 1, me = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &P);
  MPI_Comm_rank(MPI_COMM_WORLD, &me);

  // Visibility orders: identity, reversed, and a shuffle (the same on every rank).
  std::vector<std::vector<int>> orders(3, std::vector<int>(size_t(P)));
  std::iota(orders[0].begin(), orders[0].end(), 0);
  orders[1].assign(orders[0].rbegin(), orders[0].rend());
  orders[2] = orders[0];
  std::shuffle(orders[2].begin(), orders[2].end(), std::mt19937(99));

  // Sizes with an odd pixel count and one smaller than P^2 (spans of zero pixels).
  const int sizes[][2] = {{48, 48}, {7, 5}, {1, 2}};
  for (const auto& wh : sizes) {
    const vr::Image layer = random_layer(wh[0], wh[1], me);
    for (const auto& order : orders) {
      vr::mpi::CompositeStats stats;
      const vr::Image swap = vr::mpi::composite_binary_swap(MPI_COMM_WORLD, layer, order, &stats);
      const vr::Image direct = vr::mpi::composite_direct_send(MPI_COMM_WORLD, layer, order);
      if (me == 0) {
        check(swap.width == wh[0] && swap.height == wh[1], "composite has the layer size");
        // Over is associative; binary swap only groups the products differently.
        const double d = max_diff(swap, direct);
        check(d <= 1e-6, "binary swap equals direct send", d);
      } else {
        check(swap.pixels.empty(), "only rank 0 gets the composite");
      }
      // Bytes: one layer from every rank but rank 0 (a folded rank's whole layer, or a
      // survivor's halves and its gathered span), less from rank 0 (it gathers its own span).
      const double layer_bytes = double(layer.pixels.size()) * 16.0;
      if (me == 0) check(double(stats.bytes_sent) <= layer_bytes, "rank 0 sends at most one layer", double(stats.bytes_sent));
      else check(double(stats.bytes_sent) == layer_bytes, "every other rank sends one layer", double(stats.bytes_sent));
    }
  }

  // Closed form: P layers of uniform opacity a, colour c*a: alpha 1-(1-a)^P; with the front
  // layer opaque red and the rest green, the composite is exactly the front layer's.
  {
    const float a = 0.3f;
    vr::Image layer(9, 4);
    for (auto& p : layer.pixels) p = {0.5f * a, 0.25f * a, 0.0f, a};
    const vr::Image c = vr::mpi::composite_binary_swap(MPI_COMM_WORLD, layer, orders[2]);
    if (me == 0) {
      const double alpha = 1.0 - std::pow(1.0 - a, P);
      for (const auto& p : c.pixels) {
        check(std::abs(p.w - alpha) < 1e-6, "uniform layers: alpha = 1-(1-a)^P", p.w);
        check(std::abs(p.x - 0.5 * alpha) < 1e-6, "uniform layers: colour = c*alpha", p.x);
      }
    }
    vr::Image front(9, 4);
    const bool is_front = me == orders[1][0];
    for (auto& p : front.pixels) p = is_front ? glm::vec4(1, 0, 0, 1) : glm::vec4(0, 0.5f, 0, 0.5f);
    const vr::Image f = vr::mpi::composite_binary_swap(MPI_COMM_WORLD, front, orders[1]);
    if (me == 0)
      for (const auto& p : f.pixels) check(p == glm::vec4(1, 0, 0, 1), "an opaque front layer hides the rest", p.y);
  }

  // A bad order throws on every rank before any message.
  bool threw = false;
  try {
    vr::mpi::composite_binary_swap(MPI_COMM_WORLD, random_layer(2, 2, me), std::vector<int>(size_t(P) + 1, 0));
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  check(threw, "a bad visibility order throws");

  int total = 0;
  MPI_Reduce(&failures, &total, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  if (me == 0) std::printf("test_compositor: P=%d, %s\n", P, total == 0 ? "all checks passed" : "FAILED");
  MPI_Finalize();
  return me == 0 && total != 0 ? 1 : 0;
}
