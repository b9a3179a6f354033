#include "iterate_store.hpp"

#include <hdf5.h>

#include <cstdio>
#include <span>

#include "h5/h5_handle.hpp"
#include "run_store.hpp"
#include "sweep_store.hpp"

namespace rheo2d {

namespace {

std::span<const double> view(const std::vector<double>& v) { return {v.data(), v.size()}; }

void write_profiles(hid_t loc, const EnsembleProfiles& profiles) {
  h5::Group g = h5::create_group(loc, "profiles");
  h5::set_attribute(g, "note", "ensemble mean over the replicas; <name>_stderr = sd / sqrt(n)");
  for (const auto& [name, v] : profiles) {
    h5::write_dataset<double>(g, name, view(v.first));
    h5::write_dataset<double>(g, name + "_stderr", view(v.second));
  }
}

}  // namespace

void write_iteration(const std::string& path, const Sweep& sweep, const std::vector<PointIteration>& points,
                     const SweepProvenance& prov) {
  const IterationSpec& it = *sweep.iterate;
  write_file_atomically(path, [&](hid_t file) {
    h5::set_attribute(file, "rheo2d_format", kIterateFormat);
    h5::set_attribute<std::int32_t>(file, "rheo2d_format_version", kIterateFormatVersion);
    write_sweep_provenance(file, sweep, prov);
    {
      h5::Group g = h5::create_group(file, "iterate");
      h5::set_attribute(g, "kappa", it.kappa);
      h5::set_attribute<std::int32_t>(g, "max_rounds", it.max_rounds);
      h5::set_attribute(g, "chi2_target", it.chi2_target);
      h5::set_attribute<std::int32_t>(g, "rounds_below", it.rounds_below);
      h5::set_attribute<std::int32_t>(g, "half_width", it.half_width);
    }
    h5::Group all = h5::create_group(file, "points");
    for (const PointIteration& pt : points) {
      char name[32];
      std::snprintf(name, sizeof name, "p%04d", pt.point);
      h5::Group g = h5::create_group(all, name);
      h5::set_attribute<std::int32_t>(g, "index", pt.point);
      for (const auto& [key, literal] : pt.parameters) h5::set_attribute(g, key, literal);
      h5::set_attribute(g, "status", pt.status);
      h5::set_attribute<std::int32_t>(g, "converged", pt.converged ? 1 : 0);
      h5::write_string_dataset(g, "scene_toml", sweep.points[static_cast<std::size_t>(pt.point)].scene_toml);
      {
        h5::Group c = h5::create_group(g, "couette");
        h5::set_attribute<std::int32_t>(c, "replicas", pt.couette_replicas);
        write_profiles(c, pt.couette);
      }
      std::vector<double> round, chi2, max_dev, replicas;
      h5::Group rounds = h5::create_group(g, "rounds");
      for (const IterationRound& r : pt.rounds) {
        std::snprintf(name, sizeof name, "r%03d", r.round);
        h5::Group rg = h5::create_group(rounds, name);
        h5::set_attribute<std::int32_t>(rg, "round", r.round);
        h5::set_attribute<std::int32_t>(rg, "replicas", r.replicas);
        h5::set_attribute(rg, "chi2_per_bin", r.update.chi2_per_bin);
        h5::set_attribute(rg, "pooled_variance", r.update.pooled_variance);
        write_profiles(rg, r.profiles);
        h5::write_dataset<double>(rg, "force_big", view(r.force_big));
        h5::write_dataset<double>(rg, "deviation", view(r.update.deviation));
        h5::write_dataset<double>(rg, "deviation_error", view(r.update.deviation_error));
        h5::write_dataset<double>(rg, "slope", view(r.update.slope));
        h5::write_dataset<double>(rg, "slope_error", view(r.update.slope_error));
        h5::write_dataset<double>(rg, "next_force_big", view(r.update.force_big));
        round.push_back(r.round);
        chi2.push_back(r.update.chi2_per_bin);
        max_dev.push_back(r.update.max_abs_deviation);
        replicas.push_back(r.replicas);
      }
      {
        h5::Group c = h5::create_group(g, "convergence");
        h5::set_attribute(c, "note", "one row per round: chi2_per_bin of psi_b - psi_b^C over the bulk bins "
                                     "against its error, the largest |psi_b - psi_b^C| there");
        h5::write_dataset<double>(c, "round", view(round));
        h5::write_dataset<double>(c, "chi2_per_bin", view(chi2));
        h5::write_dataset<double>(c, "max_abs_deviation", view(max_dev));
        h5::write_dataset<double>(c, "replicas", view(replicas));
      }
      {
        h5::Group f = h5::create_group(g, "final");
        h5::set_attribute(f, "m_big", pt.m_big);
        h5::set_attribute(f, "g0", pt.g0);
        h5::set_attribute(f, "n_big", pt.n_big);
        h5::set_attribute(f, "n_small", pt.n_small);
        h5::set_attribute<std::int32_t>(f, "bulk_first", pt.bulk_first);
        h5::set_attribute<std::int32_t>(f, "bulk_last", pt.bulk_last);
        h5::write_dataset<double>(f, "y", view(pt.y));
        h5::write_dataset<double>(f, "force_big", view(pt.force_big));
        h5::write_dataset<double>(f, "force_small", view(pt.force_small));
        h5::write_dataset<double>(f, "force_big_error", view(pt.force_big_error));
        h5::write_dataset<double>(f, "force_big_stat_error", view(pt.force_big_stat_error));
        h5::write_dataset<double>(f, "force_big_change", view(pt.force_big_change));
        h5::write_dataset<double>(f, "force_big_reduced", view(pt.force_big_reduced));
        h5::write_dataset<double>(f, "force_big_reduced_error", view(pt.force_big_reduced_error));
      }
    }
  });
}

}  // namespace rheo2d
