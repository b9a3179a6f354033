#include "particles.hpp"

#include <vector>

namespace rheo2d {

void ParticleStore::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &theta, &omega, &fx, &fy, &torque, &radius, &minor, &mass, &inv_mass,
                  &inv_inertia})
    v->assign(n, 0.0);
  id.assign(n, 0);
  species.assign(n, 0);
}

namespace {
template <class V>
void gather(V& v, const std::vector<std::uint32_t>& order, V& scratch) {
  scratch.assign(v.begin(), v.end());
  for (std::size_t k = 0; k < order.size(); ++k) v[k] = scratch[order[k]];
}
}  // namespace

void ParticleStore::permute_flowing(const std::vector<std::uint32_t>& order) {
  aligned_vector<double> sd;
  for (auto* v : {&x, &y, &vx, &vy, &theta, &omega, &fx, &fy, &torque, &radius, &minor, &mass, &inv_mass,
                  &inv_inertia})
    gather(*v, order, sd);
  aligned_vector<std::uint32_t> si;
  gather(id, order, si);
  aligned_vector<std::uint8_t> ss;
  gather(species, order, ss);
}

}  // namespace rheo2d
