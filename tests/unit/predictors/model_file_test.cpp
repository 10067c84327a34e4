// Model file reader and writer: round trip, and one rejection per validation rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string_view>

#include "helpers.hpp"
#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/predictors.hpp"

namespace {

using namespace maherp::runtime;
namespace fs = std::filesystem;

// Builds raw file bytes from a header text and data bytes.
std::string raw(const std::string& header, const std::string& data = "") {
  std::string out(8, '\0');
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = char((n >> (8 * i)) & 0xff);
  return out + header + data;
}

std::string floats(std::initializer_list<float> v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

std::string decode_error(const std::string& bytes) {
  auto r = decode_model_file(bytes, "m.safetensors");
  EXPECT_FALSE(r) << "accepted";
  return r.error();
}

TEST(ModelFile, RoundTripKeepsTensorsAndMetadata) {
  model_file m;
  m.metadata["architecture"] = "x";
  m.metadata["seed"] = "7";
  m.put("a", {2, 3}, {1, 2, 3, 4, 5, 6});
  m.put("b", {1}, {-0.5f});
  m.put("empty", {0, 4}, {});
  std::string bytes = encode_model_file(m);
  // The header length is little-endian and the data starts 8-byte aligned.
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  EXPECT_EQ((8 + n) % 8, 0u);
  EXPECT_EQ(bytes.size(), 8 + n + 7 * 4);
  auto r = decode_model_file(bytes, "m");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r.value->metadata, m.metadata);
  ASSERT_EQ(r.value->tensors.size(), 3u);
  EXPECT_EQ(r.value->find("a")->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(r.value->find("a")->values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.value->find("b")->values, (std::vector<float>{-0.5f}));
  EXPECT_TRUE(r.value->find("empty")->values.empty());
}

TEST(ModelFile, ReadsAHandWrittenFile) {
  // Layout written by hand, as Python's safetensors writes it: offsets relative to the data.
  std::string bytes = raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[4,12]},"v":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"__metadata__":{"k":"v"}})",
                          floats({9, 1, 2}));
  auto r = decode_model_file(bytes, "m");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r.value->find("w")->values, (std::vector<float>{1, 2}));
  EXPECT_EQ(r.value->find("v")->values, (std::vector<float>{9}));
  EXPECT_EQ(r.value->metadata.at("k"), "v");
}

TEST(ModelFile, RejectsShortFile) { EXPECT_NE(decode_error("abc").find("8-byte header length"), std::string::npos); }

TEST(ModelFile, RejectsHeaderLengthPastTheEnd) {
  std::string b = raw("{}");
  b[0] = char(200);
  EXPECT_NE(decode_error(b).find("runs past the end"), std::string::npos);
}

// The line of a multi-line message that holds every one of `parts` (the file, what is wrong and
// where), or "" when none does.
std::string line_with(const std::string& message, std::initializer_list<std::string_view> parts) {
  std::size_t begin = 0;
  while (begin <= message.size()) {
    std::size_t end = message.find('\n', begin);
    if (end == std::string::npos) end = message.size();
    std::string_view line(message.data() + begin, end - begin);
    bool all = true;
    for (auto p : parts) all = all && line.find(p) != std::string_view::npos;
    if (all) return std::string(line);
    begin = end + 1;
  }
  return "";
}

#define EXPECT_PROBLEM(message, ...) EXPECT_NE(line_with(message, {__VA_ARGS__}), "") << (message)

TEST(ModelFile, RejectsMalformedJsonWithLineAndColumn) {
  // The second comma is on line 2, column 24 (counted by hand).
  auto e = decode_error(raw("{\n  \"w\": {\"dtype\": \"F32\",,}\n}"));
  EXPECT_PROBLEM(e, "m.safetensors", "not valid JSON", "line 2, column 24");
  // Cut short: the value after the colon is missing at the end of line 1.
  EXPECT_PROBLEM(decode_error(raw("{\"a\":")), "m.safetensors", "not valid JSON", "line 1");
}

TEST(ModelFile, RejectsNonObjectHeader) {
  EXPECT_PROBLEM(decode_error(raw("[1]")), "m.safetensors", "header", "must be an object",
                 "not an array");
}

TEST(ModelFile, RejectsDuplicateTensorName) {
  // nlohmann alone keeps the last of the two silently; the reader must refuse the file.
  auto e = decode_error(raw(
      R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"w":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
      floats({1, 2})));
  EXPECT_PROBLEM(e, "m.safetensors", "tensor 'w'", " at /w:", "duplicate key 'w'");
}

TEST(ModelFile, RejectsDuplicateEntryField) {
  auto e = decode_error(
      raw(R"({"w":{"dtype":"F32","shape":[1],"shape":[1],"data_offsets":[0,4]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/shape", "duplicate key 'shape'");
}

TEST(ModelFile, RejectsNonStringMetadata) {
  auto e = decode_error(raw(R"({"__metadata__":{"window":100}})"));
  EXPECT_PROBLEM(e, "m.safetensors", "metadata 'window'", "/__metadata__/window",
                 "must be a string");
  EXPECT_PROBLEM(decode_error(raw(R"({"__metadata__":[]})")), "/__metadata__", "must be an object");
}

TEST(ModelFile, RejectsOtherDtypes) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})", "ab"));
  EXPECT_PROBLEM(e, "m.safetensors", "tensor 'w'", "/w/dtype", "F16 is not supported");
}

TEST(ModelFile, RejectsBadShapeAtItsElement) {
  auto e = decode_error(
      raw(R"({"weight.q":{"dtype":"F32","shape":[1,-1],"data_offsets":[0,4]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'weight.q'", "/weight.q/shape/1", "-1 is below 0");
  e = decode_error(
      raw(R"({"w":{"dtype":"F32","shape":[2.0],"data_offsets":[0,8]}})", floats({1, 2})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/shape/0", "must be an integer");
  e = decode_error(
      raw(R"({"w":{"dtype":"F32","shape":3,"data_offsets":[0,12]}})", floats({1, 2, 3})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/shape", "must be an array");
}

TEST(ModelFile, NamesTensorsWhosePointerIsEscaped) {
  // '/' in a name is "~1" in the pointer (RFC 6901); the message names the tensor as written.
  auto e = decode_error(
      raw(R"({"enc/w~1":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'enc/w~1'", "/enc~1w~01/shape/0");
}

TEST(ModelFile, RejectsMissingAndUnknownEntryFields) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[1]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", " at /w:", "missing required field 'data_offsets'");
  // Exactly dtype, shape and data_offsets: an "x-" name is no exception here.
  e = decode_error(
      raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x-note":"hi"}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/x-note", "unknown field 'x-note'");
  e = decode_error(
      raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4,8]}})", floats({1, 2})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/data_offsets", "pair [begin, end]", "not 3 values");
  e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,"4"]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/data_offsets/1", "must be an integer");
}

TEST(ModelFile, ReportsEveryProblemOnItsOwnLine) {
  auto e = decode_error(raw(
      R"({"a":{"dtype":"F64","shape":[1],"data_offsets":[0,4]},"b":{"dtype":"F32","shape":[-2],"data_offsets":[4,8]}})",
      floats({1, 2})));
  EXPECT_PROBLEM(e, "m.safetensors: tensor 'a' at /a/dtype", "F64");
  EXPECT_PROBLEM(e, "m.safetensors: tensor 'b' at /b/shape/0", "-2 is below 0");
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
}

TEST(ModelFile, RejectsOffsetsOutsideTheData) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/data_offsets", "[0, 8] lie outside the data (4 bytes)");
  e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[0],"data_offsets":[4,0]}})", floats({1})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/data_offsets", "[4, 0] lie outside the data");
}

TEST(ModelFile, RejectsSizeNotMatchingShape) {
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", floats({1, 2})));
  EXPECT_PROBLEM(e, "tensor 'w'", "/w/data_offsets", "span 4 bytes but the shape needs 8");
}

TEST(ModelFile, RejectsOverlappingTensors) {
  auto e = decode_error(raw(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                            floats({1, 2, 3})));
  EXPECT_PROBLEM(e, "tensor 'b'", "/b/data_offsets", "its data overlaps tensor 'a'");
}

TEST(ModelFile, MetadataHelpersReadJsonText) {
  model_file m;
  m.metadata = {{"labels", R"(["a", "b"])"}, {"std", "[1, 2.5]"}, {"window", "100"}, {"dt", "0.01"},
                {"bad_list", R"(["a", 3])"}, {"fraction", "2.5"}, {"broken", "[1,"}};
  EXPECT_EQ(metadata_string_list(m, "labels"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(metadata_number_list(m, "std"), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(metadata_integer(m, "window", 1, 1000), 100);
  EXPECT_EQ(metadata_integer(m, "window", 1, 99), std::nullopt);
  EXPECT_EQ(metadata_integer(m, "fraction", 0, 10), std::nullopt);
  EXPECT_EQ(metadata_number(m, "dt"), 0.01);
  EXPECT_EQ(metadata_number(m, "labels"), std::nullopt);
  EXPECT_EQ(metadata_string_list(m, "bad_list"), std::nullopt);
  EXPECT_EQ(metadata_number_list(m, "broken"), std::nullopt);
  EXPECT_EQ(metadata_number_list(m, "missing"), std::nullopt);
}

TEST(ModelFile, RejectsNonFiniteValues) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto e = decode_error(raw(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", floats({1, nan})));
  EXPECT_NE(e.find("tensor 'w': value 1 is not finite"), std::string::npos) << e;
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(decode_model_file(raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", floats({inf})), "m"));
}

TEST(ModelFile, MissingFileNamesThePath) {
  auto r = read_model_file("/nonexistent/dir/model.safetensors");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("/nonexistent/dir/model.safetensors: cannot open"), std::string::npos);
}

TEST(ModelFile, WriteIsAtomicAndRefusesInconsistentTensors) {
  fs::path dir = fs::temp_directory_path() / "maherp_model_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  model_file m;
  m.put("a", {2}, {1, 2});
  ASSERT_FALSE(write_model_file(dir / "m.safetensors", m));
  auto r = read_model_file(dir / "m.safetensors");
  ASSERT_TRUE(r) << r.error();
  model_file bad;
  bad.tensors.push_back({"w", {3}, {1, 2}});
  auto e = write_model_file(dir / "bad.safetensors", bad);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("tensor 'w' holds 2 values"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "bad.safetensors"));
  // Nothing but the one file is left (no temporary).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

// Architecture-level checks (metadata and tensor list).
model_file valid_forecaster() {
  auto m = maherp::test::transformer_meta(transformer_forecaster_name, 2, 8, 2, 1, 16, 5, 3);
  maherp::test::fill_random(m, 1);
  return m;
}

std::string make_error(model_file m) {
  auto r = make_forecaster(std::move(m), "f.safetensors");
  EXPECT_FALSE(r) << "accepted";
  return r.error();
}

TEST(ModelArchitecture, AcceptsAValidFile) {
  auto r = make_forecaster(valid_forecaster(), "f");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r.value->get()->info().window, 5);
  EXPECT_EQ(r.value->get()->info().horizon, 3);
}

TEST(ModelArchitecture, RejectsUnknownArchitecture) {
  auto m = valid_forecaster();
  m.metadata["architecture"] = "lstm";
  auto e = make_error(m);
  EXPECT_NE(e.find("f.safetensors: metadata 'architecture' names 'lstm'"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsMissingMetadata) {
  auto m = valid_forecaster();
  m.metadata.erase("horizon");
  EXPECT_NE(make_error(m).find("metadata 'horizon'"), std::string::npos);
  m = valid_forecaster();
  m.metadata["labels"] = "[\"a\", 3]";
  EXPECT_NE(make_error(m).find("metadata 'labels'"), std::string::npos);
  m = valid_forecaster();
  m.metadata["heads"] = "3";  // does not divide d_model = 8
  EXPECT_NE(make_error(m).find("metadata 'heads' must divide d_model"), std::string::npos);
  m = valid_forecaster();
  m.metadata["normalisation_std"] = "[1, 0, 1]";
  EXPECT_NE(make_error(m).find("metadata 'normalisation_std' must be positive"), std::string::npos);
  m = valid_forecaster();
  m.metadata["target"] = "acceleration";
  EXPECT_NE(make_error(m).find("f.safetensors: metadata 'target' must be \"difference\" or \"second_difference\""),
            std::string::npos)
      << make_error(m);
  for (const char* ok : {"difference", "second_difference"}) {
    m.metadata["target"] = ok;
    EXPECT_TRUE(make_forecaster(m, "f")) << ok;
  }
  // The command line's spelling is not a file's.
  m.metadata["target"] = "second-difference";
  EXPECT_NE(make_error(m).find("metadata 'target' must be"), std::string::npos) << make_error(m);
  m = valid_forecaster();
  m.metadata["delta_scaling"] = "per_joint";
  EXPECT_NE(make_error(m).find("metadata 'delta_scaling' must be \"global\" or \"per_label\""), std::string::npos) << make_error(m);
  m.metadata["delta_scaling"] = "per-label";
  EXPECT_NE(make_error(m).find("metadata 'delta_scaling' must be"), std::string::npos)
      << make_error(m);
  m.metadata["delta_scaling"] = "per_label";
  EXPECT_NE(make_error(m).find("metadata 'normalisation_label_delta_std' must be a JSON list of one finite number per label and channel"),
            std::string::npos)
      << make_error(m);
  const auto L = metadata_string_list(m, "labels")->size(), C = metadata_string_list(m, "channels")->size();
  m.metadata["normalisation_label_delta_std"] = json_number_list(std::vector<double>(L * C + 1, 0.01));
  EXPECT_NE(make_error(m).find("per label and channel (" + std::to_string(L * C) + ")"), std::string::npos) << make_error(m);
  std::vector<double> scales(L * C, 0.01);
  scales.back() = 0;
  m.metadata["normalisation_label_delta_std"] = json_number_list(scales);
  EXPECT_NE(make_error(m).find("metadata 'normalisation_label_delta_std' must be positive"), std::string::npos) << make_error(m);
  scales.back() = 0.02;
  m.metadata["normalisation_label_delta_std"] = json_number_list(scales);
  EXPECT_TRUE(make_forecaster(m, "f"));
}

TEST(ModelArchitecture, RejectsMissingTensor) {
  auto m = valid_forecaster();
  std::erase_if(m.tensors, [](const auto& t) { return t.name == "layers.0.ffn.in.bias"; });
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'layers.0.ffn.in.bias' is missing"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsWrongShape) {
  auto m = valid_forecaster();
  m.put("label_embedding", {3, 8}, std::vector<float>(24, 0.0f));
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'label_embedding' has shape [3, 8] but architecture transformer_forecaster with this metadata needs [2, 8]"),
            std::string::npos)
      << e;
}

TEST(ModelArchitecture, RejectsExtraTensor) {
  auto m = valid_forecaster();
  m.put("stray", {1}, {0.0f});
  EXPECT_NE(make_error(m).find("tensor 'stray' is not part of architecture"), std::string::npos);
}

TEST(ModelArchitecture, RejectsCovarianceNotPositiveDefinite) {
  auto m = valid_forecaster();
  auto* c = m.find("residual_covariance");
  c->values[9] = -1.0f;  // label_1's first diagonal entry
  auto e = make_error(m);
  EXPECT_NE(e.find("tensor 'residual_covariance' of label 'label_1' is not positive definite"), std::string::npos) << e;
}

TEST(ModelArchitecture, RejectsPriorNotADistribution) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 6);
  maherp::test::fill_random(m, 2);
  m.find("prior")->values = {0.5f, 0.5f, 0.5f};
  auto r = make_classifier(m, "c");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("tensor 'prior' does not sum to 1"), std::string::npos) << r.error();
}

TEST(ModelArchitecture, RejectsKindMismatch) {
  auto m = maherp::test::transformer_meta(transformer_classifier_name, 3, 8, 2, 1, 16, 4, 6);
  maherp::test::fill_random(m, 2);
  EXPECT_NE(make_error(m).find("is a classifier, not a forecaster"), std::string::npos);
}

TEST(ModelArchitecture, RegistryListsEveryArchitecture) {
  std::vector<std::string> names;
  for (const auto& a : architectures()) names.emplace_back(a.name);
  EXPECT_EQ(names, (std::vector<std::string>{"transformer_forecaster", "transformer_classifier", "constant_velocity", "dct_ridge"}));
  EXPECT_EQ(find_architecture("nope"), nullptr);
}

}  // namespace
