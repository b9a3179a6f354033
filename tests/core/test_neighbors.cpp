// Verlet list vs. the all-pairs definition: same pair set (by stable ids) for
// random polydisperse clouds with wall rows, across the periodic boundary,
// after random moves and after PairSystem's cell-order reordering; and the
// skin guarantee: while needs_rebuild() is false no touching pair is missing,
// with and without an affine shear displacement.
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

enum class Sizes { flat50, bidisperse13, mono };

struct CloudSpec {
  Sizes sizes = Sizes::flat50;
  int n = 300;               // flowing particles
  double lx = 12.0;          // periodic width
  double height = 14.0;      // wall lines at y = 0 and y = height
  std::uint64_t seed = 1;
};

double draw_diameter(Sizes s, RandomStream& rng) {
  switch (s) {
    case Sizes::flat50: return rng.uniform(0.5, 1.5);                  // +-50% flat
    case Sizes::bidisperse13: return rng.uniform() < 0.6 ? 0.5 : 1.5;  // size ratio 1:3
    case Sizes::mono: return 1.0;
  }
  return 1.0;
}

// Flowing discs at uniform random positions (overlaps allowed: the list does
// not care) between a bottom wall row at y = 0 and a top row at y = height,
// each row tiling L_x with touching discs of diameter <= 1 (never larger than
// the flowing ones, so the cell size is set by the flowing r_max). Particles
// straddle x = 0.
PairSystem make_cloud(const CloudSpec& c) {
  RandomStream rng(c.seed);
  const int nw = static_cast<int>(std::ceil(c.lx));
  const double dw = c.lx / nw;
  PairSystem s;
  s.box = Box(c.lx);
  s.p.resize(c.n + 2 * nw);
  s.p.n_flowing = c.n;
  s.p.n_bottom = nw;
  s.p.n_top = nw;
  for (int i = 0; i < c.n; ++i)
    set_disc(s.p, i, rng.uniform(0.0, c.lx), rng.uniform(0.5, c.height - 0.5),
             0.5 * draw_diameter(c.sizes, rng));
  for (int k = 0; k < nw; ++k) {
    set_wall_disc(s.p, c.n + k, (k + 0.5) * dw, 0.0, 0.5 * dw);
    set_wall_disc(s.p, c.n + nw + k, s.box.wrap((k + 0.3) * dw), c.height, 0.5 * dw);
  }
  return s;
}

// Every configuration the comparisons run over: three size distributions, a
// roomy box and one exactly three cells wide (the smallest the cell list
// accepts, where the periodic stencil wraps onto itself).
std::vector<CloudSpec> cloud_specs(double skin) {
  std::vector<CloudSpec> out;
  for (Sizes sz : {Sizes::flat50, Sizes::bidisperse13, Sizes::mono}) {
    const double r_max = sz == Sizes::mono ? 0.5 : 0.75;
    for (double lx : {12.0, 3.0 * (2.0 * r_max + skin) + 1e-9}) {
      for (std::uint64_t seed : {1, 2, 3}) {
        CloudSpec c;
        c.sizes = sz;
        c.lx = lx;
        c.n = static_cast<int>(25 * lx);
        c.seed = seed;
        out.push_back(c);
      }
    }
  }
  return out;
}

std::string describe(const CloudSpec& c) {
  return "sizes " + std::to_string(static_cast<int>(c.sizes)) + ", L_x " + std::to_string(c.lx) +
         ", seed " + std::to_string(c.seed);
}

struct PairCensus {
  int across_boundary = 0, wall_flowing = 0, wall_wall = 0;
};
PairCensus census(const PairList& l, const ParticleStore& p, double lx) {
  PairCensus c;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const std::size_t j = l.neighbor[k];
      c.across_boundary += std::abs(p.x[i] - p.x[j]) > 0.5 * lx;
      const bool wi = p.group(i) != Group::flowing, wj = p.group(j) != Group::flowing;
      c.wall_flowing += wi != wj;
      c.wall_wall += wi && wj;
    }
  return c;
}

void expect_list_is_exact(const PairSystem& s, const std::string& what) {
  const double skin = s.list.skin();
  const auto listed = id_pairs(s.list.pairs(), s.p);
  const auto reference = reference_pairs(s.p, s.box.lx, skin);
  EXPECT_EQ(listed, reference) << what << ": Verlet list differs from the all-pairs definition";
  EXPECT_EQ(listed, id_pairs(brute_force_pairs(s.p, s.box, skin), s.p))
      << what << ": Verlet list differs from brute_force_pairs";
  // The disc loop reads pair k as (owner[k], neighbor[k]): the owners must
  // repeat the rows exactly, after every build (the list grows and is trimmed).
  const PairList& l = s.list.pairs();
  ASSERT_EQ(l.owner.size(), l.pairs()) << what;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) ASSERT_EQ(l.owner[k], i) << what << ", slot " << k;
  const PairCensus c = census(s.list.pairs(), s.p, s.box.lx);
  EXPECT_EQ(c.wall_wall, 0) << what;
  EXPECT_GT(c.across_boundary, 0) << what << ": no pair across the periodic boundary was tested";
  EXPECT_GT(c.wall_flowing, 0) << what << ": no wall-flowing pair was tested";
}

TEST(VerletList, MatchesAllPairsForRandomPolydisperseClouds) {
  int three_column_boxes = 0;
  for (const CloudSpec& c : cloud_specs(0.3)) {
    PairSystem s = make_cloud(c);
    s.list = VerletList(0.3);
    s.list.build(s.p, s.box, 0.0, 0.0);
    expect_list_is_exact(s, describe(c));
    three_column_boxes += s.list.cells().columns() == 3;
    EXPECT_GT(s.list.cells().rows(), 3) << describe(c);
  }
  EXPECT_EQ(three_column_boxes, 9) << "the narrow boxes must sit at the 3-column minimum";
}

// A list filled by hand whose owners do not cover its slots (index_owners not
// called after the last slot was added) is refused rather than read past the end.
TEST(PairList, DiscLoopRefusesAListWhoseOwnersAreNotIndexed) {
  PairSystem s = make_cloud(CloudSpec{});
  PairList l = brute_force_pairs(s.p, s.box, 0.3);
  ASSERT_GT(l.pairs(), 0u);
  PairHistory h;
  h.resize(l.pairs());
  ContactSpec spec;
  spec.friction = 0.0;
  const FrictionlessDiscs law = std::get<FrictionlessDiscs>(select_contact_law(spec, 1.0));
  const StepContext ctx{1e-3};
  EXPECT_NO_THROW(add_pair_forces(s.p, s.box, l, h, law, ctx));
  l.neighbor.push_back(l.neighbor.back());  // a slot added without index_owners()
  l.offset.back() += 1;
  h.resize(l.pairs());
  EXPECT_THROW(add_pair_forces(s.p, s.box, l, h, law, ctx), std::logic_error);
}

TEST(VerletList, MatchesAllPairsAfterRandomMoves) {
  for (const CloudSpec& c : cloud_specs(0.3)) {
    PairSystem s = make_cloud(c);
    s.list = VerletList(0.3);
    RandomStream rng(c.seed + 100);
    for (int round = 0; round < 3; ++round) {
      for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
        s.p.x[i] = s.box.wrap(s.p.x[i] + rng.uniform(-1.0, 1.0));
        s.p.y[i] = std::clamp(s.p.y[i] + rng.uniform(-1.0, 1.0), 0.5, c.height - 0.5);
      }
      s.list.build(s.p, s.box, 0.0, 0.0);
      expect_list_is_exact(s, describe(c) + ", round " + std::to_string(round));
    }
  }
}

// PairSystem::rebuild with reorder_every = 1 permutes the flowing range into
// cell order on every build: the list must still be exact by id, the ids a
// permutation that leaves the wall ranges alone, and every per-particle field
// must have moved with its id.
TEST(VerletList, MatchesAllPairsAfterPairSystemReorders) {
  for (const CloudSpec& c : cloud_specs(0.3)) {
    PairSystem s = make_cloud(c);
    s.list = VerletList(0.3);
    s.reorder_every = 1;
    RandomStream rng(c.seed + 200);
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) s.p.vx[i] = rng.uniform(-1.0, 1.0);
    const ParticleStore initial = s.p;
    s.rebuild(0.0, 0.0, false);
    bool moved = false;
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      const std::uint32_t id = s.p.id[i];
      moved |= id != i;
      if (i >= s.p.n_flowing) {
        ASSERT_EQ(id, i) << "wall particles must keep their slots";
      }
      ASSERT_EQ(s.p.x[i], initial.x[id]);
      ASSERT_EQ(s.p.y[i], initial.y[id]);
      ASSERT_EQ(s.p.vx[i], initial.vx[id]);
      ASSERT_EQ(s.p.radius[i], initial.radius[id]);
      ASSERT_EQ(s.p.inv_mass[i], initial.inv_mass[id]);
    }
    std::vector<std::uint32_t> ids(s.p.id.begin(), s.p.id.end());
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 0; k < ids.size(); ++k) ASSERT_EQ(ids[k], k) << "ids must stay a permutation";
    EXPECT_TRUE(moved) << describe(c) << ": reordering did not reorder";
    expect_list_is_exact(s, describe(c) + ", after reorder");
    // A second reorder after moving particles.
    for (std::size_t i = 0; i < s.p.n_flowing; ++i)
      s.p.x[i] = s.box.wrap(s.p.x[i] + rng.uniform(-2.0, 2.0));
    s.rebuild(0.0, 0.0, false);
    expect_list_is_exact(s, describe(c) + ", after move + reorder");
  }
}

// Index pairs currently listed (no reordering happens in the tests below, so
// indices are ids).
std::set<IdPair> listed_pairs(const VerletList& l, const ParticleStore& p) {
  return id_pairs(l.pairs(), p);
}
// Interacting pairs (gap below `reach`: touching for reach 0) not in the list.
int missed_contacts(const std::set<IdPair>& listed, const ParticleStore& p, double lx, double reach = 0.0) {
  int missed = 0;
  for (const IdPair& pr : reference_pairs(p, lx, reach)) missed += !listed.count(pr);
  return missed;
}

// The rebuild criterion as documented: without strain, a rebuild is due once
// some particle has moved more than skin/2 since the build (two particles
// closing head-on then eat the whole skin together).
TEST(VerletList, NeedsRebuildExactlyWhenADisplacementExceedsHalfTheSkin) {
  const double skin = 0.3;
  PairSystem s = make_cloud(CloudSpec{});
  s.list = VerletList(skin);
  s.list.build(s.p, s.box, 0.0, 0.0);
  EXPECT_FALSE(s.list.needs_rebuild(s.p, s.box, 0.0));
  for (double angle : {0.0, 1.0, 2.5, 4.0}) {
    for (std::size_t i : {std::size_t{0}, std::size_t{17}}) {
      ParticleStore p = s.p;
      p.x[i] = s.box.wrap(p.x[i] + 0.499 * skin * std::cos(angle));
      p.y[i] += 0.499 * skin * std::sin(angle);
      EXPECT_FALSE(s.list.needs_rebuild(p, s.box, 0.0)) << "angle " << angle;
      p = s.p;
      p.x[i] = s.box.wrap(p.x[i] + 0.501 * skin * std::cos(angle));
      p.y[i] += 0.501 * skin * std::sin(angle);
      EXPECT_TRUE(s.list.needs_rebuild(p, s.box, 0.0)) << "angle " << angle;
    }
  }
}

// Skin guarantee, adversarial: two discs just outside the list cutoff close
// head-on, each moving half the distance; the moment they touch, a rebuild
// must already be due (they touch after each moved skin/2 + 1e-9).
TEST(VerletList, HeadOnApproachTriggersRebuildBeforeContact) {
  const double skin = 0.3, ra = 0.5, rb = 0.25;
  PairSystem s = two_discs(ra, rb, ra + rb + skin + 2e-9, 0.0, 0.0, 12.0);
  s.list = VerletList(skin);
  s.list.build(s.p, s.box, 0.0, 0.0);
  ASSERT_EQ(s.list.pairs().pairs(), 0u) << "start just outside the cutoff";
  const double step = 1e-4;
  bool touched = false;
  for (int k = 1; k < 10000 && !touched; ++k) {
    s.p.x[0] += 0.5 * step;
    s.p.x[1] -= 0.5 * step;
    touched = s.p.x[1] - s.p.x[0] < ra + rb;
    if (touched) {
      EXPECT_TRUE(s.list.needs_rebuild(s.p, s.box, 0.0)) << "contact missed";
    }
  }
  EXPECT_TRUE(touched);
}

// Skin guarantee, random: from a build, every flowing particle random-walks
// (steps of 0.01 <d> per coordinate). While needs_rebuild() is false no
// touching pair may be missing. The walk goes on without rebuilding until
// contacts are actually missed, so the check is shown to be sensitive.
// With strain: the same under an affine shear x += dg (y - y_bot) (walls
// included: the top row moves dg H), passing dg to needs_rebuild; pure affine
// motion by less than the affine budget must not by itself demand a rebuild.
// With a reach (lubrication), "interacting" means a gap below the reach.
void random_walk_skin_check(double strain_per_step, std::uint64_t seed, double reach = 0.0) {
  const double skin = 0.3;
  for (Sizes sz : {Sizes::flat50, Sizes::bidisperse13}) {
    CloudSpec c;
    c.sizes = sz;
    c.seed = seed;
    PairSystem s = make_cloud(c);
    s.list = VerletList(skin, reach);
    const double y_bot = 0.0;
    s.list.build(s.p, s.box, 0.0, y_bot);
    const auto listed = listed_pairs(s.list, s.p);
    const std::vector<double> x0(s.p.x.begin(), s.p.x.end());
    std::vector<double> dx(s.p.size(), 0.0);  // accumulated non-affine displacement
    RandomStream rng(seed * 31 + static_cast<int>(sz));
    int steps_without_rebuild = 0, missed_events = 0;
    for (int k = 1; k <= 400; ++k) {
      const double strain = k * strain_per_step;
      for (std::size_t i = 0; i < s.p.size(); ++i) {
        if (i < s.p.n_flowing) {
          dx[i] += rng.uniform(-0.01, 0.01);
          s.p.y[i] += rng.uniform(-0.01, 0.01);
        }
        s.p.x[i] = s.box.wrap(x0[i] + dx[i] + strain * (s.p.y[i] - y_bot));
      }
      // (needs_rebuild is a function of the present displacements, so in a
      // random walk it may return to false; only the guarantee is checked.)
      const bool rebuild = s.list.needs_rebuild(s.p, s.box, strain);
      const int missed = missed_contacts(listed, s.p, s.box.lx, reach);
      if (!rebuild) {
        ++steps_without_rebuild;
        ASSERT_EQ(missed, 0) << "contact missed while no rebuild was due, step " << k;
      }
      missed_events += missed > 0;
    }
    EXPECT_GT(steps_without_rebuild, 3) << "rebuild demanded at once: criterion too eager";
    EXPECT_GT(missed_events, 0) << "walk too short to test the guarantee";
  }
}

TEST(VerletList, NoContactMissedWhileNoRebuildIsDue) { random_walk_skin_check(0.0, 5); }

// A list with a reach (lubrication) is the all-pairs set at reach + skin, and
// its rebuild test keeps every pair within the reach listed under shear.
TEST(VerletList, WithAReachListsAllPairsWithinReachPlusSkinAndMissesNoneUnderShear) {
  const double reach = 0.45;
  for (const CloudSpec& c : cloud_specs(0.3 + reach)) {
    PairSystem s = make_cloud(c);
    s.list = VerletList(0.3, reach);
    s.list.build(s.p, s.box, 0.0, 0.0);
    const auto listed = id_pairs(s.list.pairs(), s.p);
    EXPECT_EQ(listed, reference_pairs(s.p, s.box.lx, 0.3 + reach)) << describe(c);
    EXPECT_EQ(listed, id_pairs(brute_force_pairs(s.p, s.box, 0.3 + reach), s.p)) << describe(c);
  }
  random_walk_skin_check(2e-3, 7, reach);
}

TEST(VerletList, NoContactMissedUnderAffineShearWhileNoRebuildIsDue) {
  random_walk_skin_check(2e-3, 6);
}

TEST(VerletList, PureAffineShearWithinBudgetNeedsNoRebuild) {
  const double skin = 0.3;
  CloudSpec c;
  c.sizes = Sizes::flat50;
  PairSystem s = make_cloud(c);
  s.list = VerletList(skin);
  s.list.build(s.p, s.box, 0.0, 0.0);
  const auto listed = listed_pairs(s.list, s.p);
  const std::vector<double> x0(s.p.x.begin(), s.p.x.end());
  // Affine budget: |dg| (2 r_max + skin) < skin, so up to dg = skin / (2 r_max + skin).
  const double dg_max = skin / (2.0 * s.list.max_radius() + skin);
  for (double f : {0.25, 0.5, 0.9}) {
    const double dg = f * dg_max;
    for (std::size_t i = 0; i < s.p.size(); ++i) s.p.x[i] = s.box.wrap(x0[i] + dg * s.p.y[i]);
    EXPECT_FALSE(s.list.needs_rebuild(s.p, s.box, dg))
        << "the top row moved " << dg * c.height << " affinely; that alone needs no rebuild";
    EXPECT_EQ(missed_contacts(listed, s.p, s.box.lx), 0);
    EXPECT_TRUE(s.list.needs_rebuild(s.p, s.box, 0.0))
        << "the same displacement reported without its strain must demand a rebuild";
  }
  for (std::size_t i = 0; i < s.p.size(); ++i) s.p.x[i] = s.box.wrap(x0[i] + 1.01 * dg_max * s.p.y[i]);
  EXPECT_TRUE(s.list.needs_rebuild(s.p, s.box, 1.01 * dg_max)) << "beyond the affine budget";
}

// Pure affine shear within the affine budget needs no rebuild even when the
// shift of the upper rows exceeds L_x / 2 (the affine shift is subtracted
// before taking the nearest image; otherwise tall cells rebuild every
// L_x / (2 H) of strain).
TEST(VerletList, PureAffineShearInTallCellNeedsNoRebuild) {
  const double skin = 0.3, r = 0.5, height = 60.0;
  const int n = 40;
  PairSystem s;
  s.box = Box(12.0);
  s.p.resize(n);
  s.p.n_flowing = n;
  for (int i = 0; i < n; ++i) set_disc(s.p, i, s.box.wrap(0.7 * i), 0.5 + (height / n) * i, r);
  s.list = VerletList(skin);
  s.list.build(s.p, s.box, 0.0, 0.0);
  const std::vector<double> x0(s.p.x.begin(), s.p.x.end());
  const double dg = 0.5 * skin / (2.0 * r + skin);  // half the affine budget
  for (int i = 0; i < n; ++i) s.p.x[i] = s.box.wrap(x0[i] + dg * s.p.y[i]);
  ASSERT_GT(dg * s.p.y[n - 1], 0.5 * s.box.lx) << "the top rows must shift by more than L_x/2";
  EXPECT_FALSE(s.list.needs_rebuild(s.p, s.box, dg));
}

}  // namespace
}  // namespace rheo2d::test
