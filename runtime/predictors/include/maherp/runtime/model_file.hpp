// Predictor model files in the safetensors layout: reader (validating) and atomic writer.
//
// Layout (docs/models.md): 8-byte little-endian header length N, N bytes of JSON header, then the
// data. The header maps each tensor name to {"dtype": "F32", "shape": [...], "data_offsets":
// [begin, end]} (offsets relative to the data, which starts at 8 + N), plus "__metadata__", an
// object of string values (architecture, hyper-parameters, labels, channels, window, horizon,
// normalisation, training-data checksum, command, seed).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/result.hpp"

namespace maherp::runtime {

struct model_tensor {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<float> values;  // C order, shape's product elements
};

// What a model file holds: string metadata and float32 tensors, in file order after reading.
struct model_file {
  std::map<std::string, std::string> metadata;
  std::vector<model_tensor> tensors;
  const model_tensor* find(std::string_view name) const;
  model_tensor* find(std::string_view name);
  // Adds (or replaces) a tensor; values must hold the shape's product.
  model_tensor& put(std::string name, std::vector<std::int64_t> shape, std::vector<float> values);
};

// The readers of model files return a result (result.hpp) whose problems each name the file and
// what is wrong in it ("FILE: tensor 'w': ..."), never an exception for bad input: a model is
// read by a path, a data set or a tables file names, so the message carries it. error() gives
// them one per line.

// Encodes a model file's bytes (tensors in the order given, 8-byte aligned data as safetensors
// writes it); the metadata keys are sorted.
std::string encode_model_file(const model_file& m);
// Decodes and validates bytes as a model file: header length inside the bytes, JSON well formed
// with no key given twice, every entry a tensor with exactly dtype F32, a shape of non-negative
// integers and offsets inside the data, of the shape's size and overlapping no other tensor, every
// value finite; metadata values strings. `source` names the file in messages; each problem of the
// header is one line naming the tensor (or metadata key) and its JSON pointer in the header.
result<model_file> decode_model_file(std::string_view bytes, std::string_view source);
// Reads and decodes a file.
result<model_file> read_model_file(const std::filesystem::path& path);
// Writes atomically (temporary file and rename): an interrupted write leaves nothing at `path`.
std::optional<std::string> write_model_file(const std::filesystem::path& path, const model_file& m);

// Metadata helpers: the values are strings; list and number values are JSON text inside them.
std::optional<std::string> metadata_string(const model_file& m, std::string_view key);
// Parses a JSON array of strings (e.g. labels, channels); nullopt if missing or not one.
std::optional<std::vector<std::string>> metadata_string_list(const model_file& m, std::string_view key);
// Parses a JSON array of numbers; nullopt if missing or not one (or a value not finite).
std::optional<std::vector<double>> metadata_number_list(const model_file& m, std::string_view key);
// Parses a whole number in [lo, hi]; nullopt if missing, not a whole number or out of range.
std::optional<std::int64_t> metadata_integer(const model_file& m, std::string_view key,
                                             std::int64_t lo, std::int64_t hi);
// Parses a finite number; nullopt if missing or not one.
std::optional<double> metadata_number(const model_file& m, std::string_view key);
// JSON text of a list of strings / numbers, as the writer stores them.
std::string json_string_list(const std::vector<std::string>& v);
std::string json_number_list(const std::vector<double>& v);

}  // namespace maherp::runtime
