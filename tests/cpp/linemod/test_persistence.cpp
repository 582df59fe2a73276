// Save/load round trip, a seeded fuzz of the loader (truncations and bit flips), and merging
// detectors trained apart (the serialized bytes are the identity test).
#include <cstdlib>
#include <cstring>
#include <random>

#include "linemod/detector.hpp"
#include "lm_test_util.hpp"

using namespace posemotion::linemod;

namespace {

Detector trained() {
  Settings s;
  s.modalities = {Modality::ColorGradient, Modality::DepthNormal};
  s.num_features = 40;
  Detector det(s);
  const std::string dir = lmtest::kLinemodDir;
  const Frame f{lmtest::read_rgb(dir + "train_rgb.png"), lmtest::read_gray(dir + "train_dep.png"), lmtest::linemod_K()};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(2, 3) = 0.8;
  det.add_template("obj", f, lmtest::read_gray(dir + "train_mask.png"), T);
  const Frame q{lmtest::read_rgb(dir + "0000_rgb.png"), lmtest::read_gray(dir + "0000_dep.png"), lmtest::linemod_K()};
  det.add_template("patch", q, lmtest::ellipse_mask(q.rgb.size(), 330, 250, 60, 50));
  return det;
}

int cases() {
  const char* env = std::getenv("POSEMOTION_PROPERTY_CASES");
  return env ? std::max(1, std::atoi(env)) : 3000;
}

}  // namespace

TEST(LinemodPersistence, RoundTripGivesIdenticalMatches) {
  const Detector det = trained();
  const std::string path = ::testing::TempDir() + "/linemod_roundtrip.pmlm";
  det.save(path);
  const Detector back = Detector::load(path);
  EXPECT_EQ(back.settings().modalities, det.settings().modalities);
  EXPECT_EQ(back.settings().num_features, 40);
  ASSERT_EQ(back.num_templates(), det.num_templates());
  EXPECT_TRUE(back.template_set(0).has_pose);
  EXPECT_DOUBLE_EQ(back.template_set(0).T_cam_obj(2, 3), 0.8);
  EXPECT_TRUE(back.template_set(0).has_K);
  const std::string dir = lmtest::kLinemodDir;
  const Frame q{lmtest::read_rgb(dir + "0000_rgb.png"), lmtest::read_gray(dir + "0000_dep.png"), lmtest::linemod_K()};
  const std::vector<Match> a = det.match(q, 60.0f), b = back.match(q, 60.0f);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].y, b[i].y);
    EXPECT_EQ(a[i].raw, b[i].raw);
    EXPECT_EQ(a[i].template_id, b[i].template_id);
  }
  EXPECT_EQ(back.serialize(), det.serialize());
}

TEST(LinemodPersistence, MergeOfDetectorsTrainedApartEqualsTrainingOneAfterTheOther) {
  const Detector together = trained();  // "obj" then "patch"
  Detector first(together.settings()), second(together.settings());
  first.add_loaded_set(together.template_set(0));
  second.add_loaded_set(together.template_set(1));
  first.merge(second);
  EXPECT_EQ(first.serialize(), together.serialize());
  ASSERT_EQ(first.num_templates(), 2);
  EXPECT_EQ(first.template_set(1).class_id, "patch");

  Detector self = trained();  // merging a detector into itself doubles it, in order
  self.merge(self);
  ASSERT_EQ(self.num_templates(), 4);
  EXPECT_EQ(self.template_set(2).class_id, "obj");
  EXPECT_EQ(self.template_set(3).class_id, "patch");

  Settings other = together.settings();
  other.num_features = 20;
  Detector mismatched(other);
  EXPECT_THROW(first.merge(mismatched), std::invalid_argument);
  EXPECT_EQ(first.num_templates(), 2);  // unchanged
  Settings threads = together.settings();
  threads.num_threads = 3;  // not a template setting
  Detector more_threads(threads);
  more_threads.merge(second);
  EXPECT_EQ(more_threads.num_templates(), 1);
}

TEST(LinemodPersistence, CorruptFilesRaiseNeverCrash) {
  const std::vector<std::uint8_t> good = trained().serialize();
  std::mt19937 rng(12345);
  const int n = cases();
  int rejected = 0;
  for (int k = 0; k < n; ++k) {
    std::vector<std::uint8_t> bad = good;
    const int kind = k % 3;
    if (kind == 0) {
      bad.resize(std::uniform_int_distribution<size_t>(0, good.size() - 1)(rng));
    } else {
      const int flips = kind == 1 ? 1 : 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < flips; ++i) bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    }
    try {
      Detector::deserialize(bad.data(), bad.size(), "fuzz");
      ADD_FAILURE() << "corruption " << k << " was accepted";
    } catch (const std::invalid_argument&) {
      ++rejected;
    }
  }
  EXPECT_EQ(rejected, n);
  EXPECT_THROW(Detector::load(::testing::TempDir() + "/does_not_exist.pmlm"), std::invalid_argument);
}

namespace {
std::uint32_t crc32_ieee(const std::uint8_t* p, size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}
}  // namespace

TEST(LinemodPersistence, DamageBehindAValidChecksumIsRangeCheckedOrHarmless) {
  // Flip payload bits and recompute the CRC, so that only the field checks stand between the
  // damage and the matcher: the loader must reject the file, or the detector it returns must
  // match without reading out of bounds (run under ASan by `make sanitize`).
  const std::vector<std::uint8_t> good = trained().serialize();
  const size_t header = 24;
  const cv::Mat rgb = lmtest::read_rgb(std::string(lmtest::kLinemodDir) + "0000_rgb.png");
  const cv::Mat dep = lmtest::read_gray(std::string(lmtest::kLinemodDir) + "0000_dep.png");
  std::mt19937 rng(99);
  const int n = std::max(1, cases() / 10);
  int rejected = 0, accepted = 0;
  for (int k = 0; k < n; ++k) {
    std::vector<std::uint8_t> bad = good;
    const size_t i = header + rng() % (bad.size() - header);
    bad[i] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    const std::uint32_t crc = crc32_ieee(bad.data() + header, bad.size() - header);
    std::memcpy(bad.data() + 20, &crc, 4);
    try {
      const Detector det = Detector::deserialize(bad.data(), bad.size(), "fuzz");
      ++accepted;
      if (accepted <= 20) det.match(Frame{rgb, dep, lmtest::linemod_K()}, 50.0f);  // must not crash
    } catch (const std::invalid_argument&) {
      ++rejected;
    }
  }
  EXPECT_EQ(rejected + accepted, n);
  EXPECT_GT(rejected, 0) << "no range check fired";
}
