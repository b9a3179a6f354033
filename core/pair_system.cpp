#include "pair_system.hpp"

namespace rheo2d {

void PairSystem::rebuild(double shear_strain, double y_bottom, bool keep_history) {
  const bool had_list = !list.pairs().offset.empty() && history.spring.size() == list.pairs().pairs();
  if (keep_history && had_list) parked_.save(list.pairs(), history, p.id.data());
  list.build(p, box, shear_strain, y_bottom);
  if (reorder_every > 0 && builds % reorder_every == 0 && p.n_flowing > 1) {
    // Cell order of the flowing particles (walls keep their fixed ranges).
    std::vector<std::uint32_t> order;
    order.reserve(p.n_flowing);
    for (std::uint32_t i : list.cells().sorted())
      if (i < p.n_flowing) order.push_back(i);
    p.permute_flowing(order);
    list.build(p, box, shear_strain, y_bottom);
  }
  ++builds;
  skin_consumed = 0;
  if (p.ellipses) lambda.assign(list.pairs().pairs(), kEllipseLambdaAuto);
  if (keep_history) {
    if (had_list) parked_.restore(list.pairs(), history, p.id.data());
    else history.resize(list.pairs().pairs());
    parked_.release();  // (parked only across the build: no memory held between builds)
  }
}

}  // namespace rheo2d
