// Sensor chains for tests.
#ifndef IRONFIT_TESTS_TEST_CHAIN_H_
#define IRONFIT_TESTS_TEST_CHAIN_H_

#include <gtest/gtest.h>

#include "sensors/sensor_chain.h"

namespace ironfit {

// A chain the options must describe validly (the test fails otherwise).
inline SensorChain MakeChain(SensorModel model, std::array<int, 3> asa = {128, 128, 128},
                             int bits = 16) {
  SensorOptions options;
  options.model = model;
  options.asa = asa;
  options.ak8963_bits = bits;
  SensorChain chain;
  EXPECT_TRUE(SensorChain::Create(options, &chain).ok());
  return chain;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_TEST_CHAIN_H_
