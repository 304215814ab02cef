#include <gtest/gtest.h>
#include <complex>
#include <numbers>
#include "core/rf/localizer.hpp"
#include "core/rf/epc.hpp"
#include "sim/rf/rf_channel.hpp"
using namespace rfgrasp;
using geometry::Vec3;
TEST(Dbg, Score) {
  auto c = sim::RfChannelConfig::defaults();
  c.phase_noise_rad = 0; c.rssi_noise_db = 0; c.noise_floor_dbm = -400; c.reflectors.clear();
  auto ch = sim::RfChannel::create(c);
  auto epc = *rf::encodeSgtin96(*rf::sgtinFromGtin("00614141123452", 7, 2));
  geometry::Pose T = geometry::Pose::Identity(); Vec3 p(0.6,0.1,0.05); T.translation()=p;
  ch->setTags({{epc, T, 0.0}});
  auto reads = *ch->readCycle(2.0);
  auto score = [&](const Vec3& q){ std::complex<double> s{}; for (auto& r: reads){ auto& a = c.antennas[r.antenna-1]; double d=(q-a.T_W_A.translation()).norm(); double k=4*std::numbers::pi*r.frequency_hz/rf::kSpeedOfLight_m_s; s+=std::polar(1.0, r.phase_rad - a.phase_offset_rad - k*d);} return std::abs(s);};
  printf("N=%zu truth=%f est=%f\n", reads.size(), score(p), score(Vec3(0.67591498592971211, 0.050087453811146369,   0.2445471941616639)));
  auto loc = *rf::Localizer::create(ch->antennas());
  rf::AntennaCalibration cal; for (auto& a: c.antennas) cal.phase_offset_rad[a.port]=a.phase_offset_rad;
  ASSERT_TRUE(loc.setCalibration(cal));
  auto e = loc.localize(reads);
  printf("est %f %f %f score %f amb %f rms %f\n", e->p_W.x(), e->p_W.y(), e->p_W.z(), score(e->p_W), e->ambiguity, e->phase_rms_rad);
}
