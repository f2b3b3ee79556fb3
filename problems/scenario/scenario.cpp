#include "isac/problems/scenario/scenario.hpp"

#include <cmath>

namespace isac {
namespace {

double db_to_linear(double db) { return std::pow(10.0, db / 10.0); }
double dbm_to_watt(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }

}  // namespace

double Scenario::noise_power_w() const {
  return dbm_to_watt(channel.n0_dbm_per_hz) * channel.bandwidth_hz;
}

double Scenario::tx_power_w() const { return dbm_to_watt(channel.power_dbm); }

double Scenario::alpha0() const { return db_to_linear(channel.alpha0_db); }

double Scenario::beta0() const { return db_to_linear(channel.beta0_db); }

double Scenario::processing_gain() const { return channel.processing_gain * channel.bandwidth_hz; }

double Scenario::comm_snr_at_1m() const { return tx_power_w() * alpha0() / noise_power_w(); }

double Scenario::sensing_gamma() const {
  return tx_power_w() * processing_gain() * beta0() / (channel.a * noise_power_w());
}

double Scenario::range_noise_coeff() const {
  return channel.a * noise_power_w() / (tx_power_w() * processing_gain() * beta0());
}

// The in-class initialisers of scenario.hpp are the MODEL.md defaults; this function is the
// single named place that promises so.
Scenario default_scenario() { return Scenario{}; }

}  // namespace isac
