// Tangential-spring history across list rebuilds and particle reorders: each
// contact's spring, looked up by the stable ids of its pair, must be exactly
// the same before and after PairSystem::rebuild (with reordering), oriented
// for whichever particle is listed first afterwards.
#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

struct Spring {
  double sigma;
  std::uint32_t first_id;  // id of the particle whose list row holds the slot
};

// Every non-zero spring by pair. The spring is a scalar along the contact's
// tangent t = z x n, the same from either side (n, t and the spring vector
// all flip), so a pair listed the other way round keeps the same number.
std::map<IdPair, Spring> springs_by_id(const PairSystem& s) {
  std::map<IdPair, Spring> out;
  const auto& l = s.list.pairs();
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const double sigma = s.history.spring[k];
      if (sigma == 0.0) continue;
      const std::uint32_t a = s.p.id[i], b = s.p.id[l.neighbor[k]];
      out[id_pair(a, b)] = {sigma, a};
    }
  return out;
}

// Contact forces per id (fx, fy, torque).
std::vector<std::array<double, 3>> forces_by_id(const ParticleStore& p) {
  std::vector<std::array<double, 3>> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.fx[i], p.fy[i], p.torque[i]};
  return out;
}

// The packing of make_packing, sheared: the top wall row is moved at U = 10
// (kinematically, like ShearWalls) so particles keep changing cells, pairs
// keep forming and breaking, and reorders keep changing the order.
struct ShearedPacking {
  PairSystem s = make_packing(PackingSpec{});
  FrictionalDiscs law;
  StepContext ctx;
  double dt = 0, u_top = 10.0;
  ShearedPacking() {
    s.reorder_every = 0;  // rebuilds inside steps keep order; tests reorder explicitly
    ContactSpec spec;
    spec.kn_over_P = 1e4;
    spec.restitution = 0.5;
    spec.friction = 0.4;
    dt = collision_time(0.5 * lightest_mass(s.p), spec.kn_over_P) / 50.0;
    law = make_law<FrictionalDiscs>(spec);
    ctx = {dt};
    for (std::size_t i = s.p.top_begin(); i < s.p.size(); ++i) s.p.vx[i] = u_top;
    start(s, law, ctx);
  }
  template <class BeforeRebuild, class AfterRebuild>
  void step(BeforeRebuild&& before, AfterRebuild&& after) {
    kick(s.p, 0.5 * dt);
    drift(s.p, s.box, dt);
    for (std::size_t i = s.p.top_begin(); i < s.p.size(); ++i)
      s.p.x[i] = s.box.wrap(s.p.x[i] + u_top * dt);
    before();
    after(s.rebuild_if_needed(0.0, 0.0, true));
    s.zero_forces();
    s.add_contact_forces(law, ctx);
    kick(s.p, 0.5 * dt);
  }
  void step() {
    step([] {}, [](bool) {});
  }
};

// A sheared frictional packing is integrated; every 50 steps a rebuild
// with reordering is forced (reorder_every = 1). Springs must survive
// bit-for-bit: saving negates a spring when the first listed id is the higher
// one and restoring negates it back, and -(-s) == s exactly in IEEE
// arithmetic, so any difference is a bug (lost, misassigned or mis-oriented
// history), not round-off. After the first reorder, indices no longer follow
// ids, so many pairs are listed from their higher id: the negating path is
// exercised (counted).
TEST(ContactHistory, SpringsSurviveRebuildsAndReorders) {
  ShearedPacking sim;
  PairSystem& s = sim.s;
  const auto& law = sim.law;
  const StepContext ctx = sim.ctx;
  long compared = 0, from_higher_id = 0, reordered = 0;
  for (int step = 1; step <= 3000; ++step) {
    sim.step();
    if (step % 50 != 0) continue;

    const auto before = springs_by_id(s);
    const std::vector<std::uint32_t> ids_before(s.p.id.begin(), s.p.id.end());
    const PairSystem untouched = s;  // same state, no rebuild
    s.reorder_every = 1;
    s.rebuild(0.0, 0.0, /*keep_history=*/true);
    s.reorder_every = 0;
    reordered += !std::equal(ids_before.begin(), ids_before.end(), s.p.id.begin());
    const auto after = springs_by_id(s);

    ASSERT_GT(before.size(), 100u) << "need many sticking contacts";
    ASSERT_EQ(after.size(), before.size()) << "springs lost or invented at step " << step;
    for (const auto& [key, sp] : before) {
      const auto it = after.find(key);
      ASSERT_NE(it, after.end()) << "spring of ids " << key.first << "," << key.second << " lost";
      ASSERT_EQ(it->second.sigma, sp.sigma) << "ids " << key.first << "," << key.second;
      from_higher_id += it->second.first_id != std::min(key.first, key.second);
      ++compared;
    }

    // The forces that follow are the same per id up to summation order: the
    // per-particle sums visit the same contacts in a different order, so
    // 1e-12 of the largest force (a few hundred roundings of 1e-16 at most).
    PairSystem a = untouched;
    a.zero_forces();
    a.add_contact_forces(law, ctx);
    PairSystem b = s;
    b.zero_forces();
    b.add_contact_forces(law, ctx);
    const auto fa = forces_by_id(a.p), fb = forces_by_id(b.p);
    double scale = 0;
    for (const auto& f : fa) scale = std::max({scale, std::abs(f[0]), std::abs(f[1]), std::abs(f[2])});
    for (std::size_t id = 0; id < fa.size(); ++id)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(fa[id][c], fb[id][c], 1e-12 * scale) << "id " << id << " component " << c;
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(from_higher_id, 100) << "no spring listed from the higher id: the swap symmetry went untested";
  EXPECT_GT(reordered, 10) << "the reorders rarely changed the particle order";
}

// Without reordering, a rebuild after the particles moved (a new list with
// pairs added and dropped, and pairs whose cells changed now listed from the
// other particle) hands every persisting contact its spring back, and pairs
// that separated beyond the list cutoff are gone. A small skin (0.02) makes
// the automatic rebuilds frequent in the caged packing.
TEST(ContactHistory, SpringsSurvivePlainRebuildAfterMotion) {
  ShearedPacking sim;
  PairSystem& s = sim.s;
  s.list = VerletList(0.05);
  s.rebuild(0.0, 0.0, true);
  const std::int64_t builds0 = s.builds;
  long compared = 0, flipped = 0, dropped = 0;
  std::map<IdPair, Spring> before;
  for (int step = 0; step < 3000; ++step) {
    sim.step([&] { before = springs_by_id(s); },
             [&](bool rebuilt) {
               if (!rebuilt) return;
               const auto after = springs_by_id(s);
               for (const auto& [key, sp] : before) {
                 const auto it = after.find(key);
                 if (it == after.end()) {
                   // Dropped: the pair must now be beyond the list cutoff.
                   const std::size_t i = index_of_id(s.p, key.first), j = index_of_id(s.p, key.second);
                   const double d = std::hypot(s.box.nearest(s.p.x[i] - s.p.x[j]), s.p.y[i] - s.p.y[j]);
                   EXPECT_GE(d, s.p.radius[i] + s.p.radius[j] + s.list.skin());
                   ++dropped;
                   continue;
                 }
                 EXPECT_EQ(it->second.sigma, sp.sigma);
                 flipped += it->second.first_id != sp.first_id;
                 ++compared;
               }
               EXPECT_LE(after.size(), before.size()) << "a rebuild cannot invent springs";
             });
  }
  EXPECT_GT(s.builds - builds0, 10) << "too few automatic rebuilds";
  EXPECT_GT(compared, 1000);
  EXPECT_GT(flipped, 10) << "too few pairs changed their listing particle: orientation untested";
  RecordProperty("dropped", std::to_string(dropped));
}

// ContactHistory alone against a map: a random half list over shuffled ids
// with random springs (a third zero, which are not parked), then a new list
// holding some old pairs (listed from either end, anywhere in the rows),
// pairs that are new, and particles with ids above every parked one. Every
// slot gets its pair's old spring exactly, or zero.
TEST(ContactHistory, RestoresEachPairsSpringByIdsWhateverTheSlot) {
  RandomStream rng(17);
  const std::uint32_t n = 300;
  std::vector<std::uint32_t> ids(n);
  for (std::uint32_t i = 0; i < n; ++i) ids[i] = i;
  for (std::uint32_t i = n - 1; i > 0; --i) std::swap(ids[i], ids[static_cast<std::uint32_t>(rng.uniform(0.0, i + 1.0))]);
  auto random_index = [&](std::uint32_t below) { return static_cast<std::uint32_t>(rng.uniform(0.0, below)); };
  // Old list: rows 0 .. n - 40 only (the last 40 particles, some of the
  // highest ids among them, park nothing as a first particle).
  std::map<IdPair, double> parked;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> old_pairs;
  PairList before;
  PairHistory h;
  before.offset.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const int partners = i < n - 40 ? static_cast<int>(rng.uniform(0.0, 7.0)) : 0;
    for (int c = 0; c < partners; ++c) {
      const std::uint32_t j = random_index(n);
      if (j == i || parked.count(id_pair(ids[i], ids[j])) || std::count(old_pairs.begin(), old_pairs.end(), std::make_pair(j, i)))
        continue;
      const double sigma = rng.uniform(0.0, 1.0) < 1.0 / 3.0 ? 0.0 : rng.uniform(-1.0, 1.0);
      before.neighbor.push_back(j);
      h.spring.push_back(sigma);
      old_pairs.push_back({i, j});
      if (sigma != 0.0) parked[id_pair(ids[i], ids[j])] = sigma;
    }
    before.offset[i + 1] = static_cast<std::uint32_t>(before.neighbor.size());
  }
  ContactHistory history;
  history.save(before, h, ids.data());
  EXPECT_EQ(history.size(), parked.size());
  // New list: every other old pair, half of them the other way round, plus
  // as many new pairs, in rows shuffled by building from a random row order.
  std::vector<std::vector<std::uint32_t>> rows(n);
  for (std::size_t c = 0; c < old_pairs.size(); c += 2) {
    const auto [i, j] = old_pairs[c];
    if (rng.uniform(0.0, 1.0) < 0.5) rows[i].push_back(j); else rows[j].push_back(i);
  }
  for (std::size_t c = 0; c < old_pairs.size() / 2; ++c) {
    const std::uint32_t i = random_index(n), j = random_index(n);
    if (i != j) rows[i].push_back(j);
  }
  PairList after;
  after.offset.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::size_t c = rows[i].size(); c > 1; --c) std::swap(rows[i][c - 1], rows[i][random_index(static_cast<std::uint32_t>(c))]);
    after.neighbor.insert(after.neighbor.end(), rows[i].begin(), rows[i].end());
    after.offset[i + 1] = static_cast<std::uint32_t>(after.neighbor.size());
  }
  PairHistory restored;
  history.restore(after, restored, ids.data());
  ASSERT_EQ(restored.spring.size(), after.neighbor.size());
  long kept = 0;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t k = after.offset[i]; k < after.offset[i + 1]; ++k) {
      const auto it = parked.find(id_pair(ids[i], ids[after.neighbor[k]]));
      EXPECT_EQ(restored.spring[k], it == parked.end() ? 0.0 : it->second) << "row " << i << " slot " << k;
      kept += it != parked.end();
    }
  EXPECT_GT(kept, 100) << "too few old pairs in the new list to test";
}

}  // namespace
}  // namespace rheo2d::test
