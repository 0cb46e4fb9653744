// Recordings of the bus: samples of any stance topic written to a file as
// they were taken, and read back for replay (stance-spy record / replay).
//
// File format (little-endian, as written on this host):
//   "STANCEREC 1\n"
//   records: u32 topic length, topic (UTF-8), u32 type length, type name,
//            i64 taken_ns (CLOCK_MONOTONIC), u32 size, size bytes of the
//            sample's CDR serialization (its PubSubType's, as on the wire).
// Self-describing per record, so one file may hold several topics and a
// reader can skip topics it does not know.
#pragma once

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "stance/bus/bus.hpp"

namespace stance::bus {

/// A recording could not be written or read; what() names the file and why.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecordedSample {
  std::string topic, type;
  std::int64_t taken_ns = 0;
  std::vector<unsigned char> cdr;  ///< The serialized sample.
};

class RecordWriter {
 public:
  explicit RecordWriter(const std::string& path);  ///< Throws RecordingError.
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  /// Appends `sample` as taken from `topic` at `taken_ns`. Throws RecordingError.
  template <class Msg>
  void Add(const std::string& topic, const Msg& sample, std::int64_t taken_ns);
  long count() const { return count_; }
  void Close();  ///< Flushes; throws RecordingError when writing failed.

 private:
  void Append(const std::string& topic, const std::string& type, std::int64_t taken_ns,
              const unsigned char* data, std::uint32_t size);
  std::string path_;
  std::FILE* file_ = nullptr;
  long count_ = 0;
};

class RecordReader {
 public:
  explicit RecordReader(const std::string& path);  ///< Throws RecordingError.
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;
  /// The next record; false at the end. Throws RecordingError on a truncated
  /// or malformed record (naming its index and byte offset).
  bool Next(RecordedSample& out);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  long index_ = 0;
};

/// Deserializes `s` into `out`; false when its type is not Msg's or the
/// bytes do not decode.
template <class Msg>
bool Decode(const RecordedSample& s, Msg& out);

// ---- templates ----

namespace detail {
bool Serialize(eprosima::fastdds::dds::TopicDataType& type, const void* sample,
               std::vector<unsigned char>& out);
bool Deserialize(eprosima::fastdds::dds::TopicDataType& type, const std::vector<unsigned char>& in,
                 void* sample);
}  // namespace detail

template <class Msg>
void RecordWriter::Add(const std::string& topic, const Msg& sample, std::int64_t taken_ns) {
  typename TopicOf<Msg>::PubSubType type;
  std::vector<unsigned char> bytes;
  if (!detail::Serialize(type, &sample, bytes)) {
    throw RecordingError(path_ + ": could not serialize a " + type.getName() + " sample");
  }
  Append(topic, type.getName(), taken_ns, bytes.data(), static_cast<std::uint32_t>(bytes.size()));
}

template <class Msg>
bool Decode(const RecordedSample& s, Msg& out) {
  typename TopicOf<Msg>::PubSubType type;
  if (s.type != type.getName()) return false;
  return detail::Deserialize(type, s.cdr, &out);
}

}  // namespace stance::bus
