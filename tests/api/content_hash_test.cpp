#include "api/content_hash.hpp"

#include <gtest/gtest.h>

namespace pitwall::api {
namespace {

TEST(ContentHash, Sha256MatchesTheFips180Vectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(ContentHash, KeyOrderDoesNotMatterButValuesDo) {
  const auto a = nlohmann::json::parse(R"({"mass_kg": 800, "car": "f1-2021"})");
  const auto b = nlohmann::json::parse(R"({"car": "f1-2021", "mass_kg": 800})");
  const auto c = nlohmann::json::parse(R"({"car": "f1-2021", "mass_kg": 800.5})");
  EXPECT_EQ(content_hash(a), content_hash(b));
  EXPECT_NE(content_hash(a), content_hash(c));
}

}  // namespace
}  // namespace pitwall::api
