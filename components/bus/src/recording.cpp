#include "stance/bus/recording.hpp"

#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace stance::bus {
namespace {

constexpr char kMagic[] = "STANCEREC 1\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
/// Larger than any stance sample (a ContactProblem is about 21 KB): a
/// corrupt length is caught before it allocates gigabytes.
constexpr std::uint32_t kMaxRecord = 16u << 20;

}  // namespace

namespace detail {

bool Serialize(eprosima::fastdds::dds::TopicDataType& type, const void* sample,
               std::vector<unsigned char>& out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<void*>(sample))());
  if (!type.serialize(const_cast<void*>(sample), &payload)) return false;
  out.assign(payload.data, payload.data + payload.length);
  return true;
}

bool Deserialize(eprosima::fastdds::dds::TopicDataType& type, const std::vector<unsigned char>& in,
                 void* sample) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(in.size()));
  std::memcpy(payload.data, in.data(), in.size());
  payload.length = static_cast<std::uint32_t>(in.size());
  return type.deserialize(&payload, sample);
}

}  // namespace detail

RecordWriter::RecordWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw RecordingError(path + ": cannot create: " + std::strerror(errno));
  if (std::fwrite(kMagic, 1, kMagicSize, file_) != kMagicSize) {
    throw RecordingError(path + ": cannot write");
  }
}

RecordWriter::~RecordWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void RecordWriter::Append(const std::string& topic, const std::string& type,
                          std::int64_t taken_ns, const unsigned char* data, std::uint32_t size) {
  if (file_ == nullptr) throw RecordingError(path_ + ": already closed");
  const auto put = [&](const void* p, std::size_t n) {
    if (std::fwrite(p, 1, n, file_) != n) throw RecordingError(path_ + ": write failed");
  };
  const std::uint32_t topic_size = static_cast<std::uint32_t>(topic.size());
  const std::uint32_t type_size = static_cast<std::uint32_t>(type.size());
  put(&topic_size, 4);
  put(topic.data(), topic.size());
  put(&type_size, 4);
  put(type.data(), type.size());
  put(&taken_ns, 8);
  put(&size, 4);
  put(data, size);
  ++count_;
}

void RecordWriter::Close() {
  if (file_ == nullptr) return;
  const bool ok = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw RecordingError(path_ + ": writing failed");
}

RecordReader::RecordReader(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw RecordingError(path + ": cannot open: " + std::strerror(errno));
  char magic[kMagicSize];
  if (std::fread(magic, 1, kMagicSize, file_) != kMagicSize ||
      std::memcmp(magic, kMagic, kMagicSize) != 0) {
    throw RecordingError(path + ": not a stance recording (it must start with \"STANCEREC 1\")");
  }
}

RecordReader::~RecordReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool RecordReader::Next(RecordedSample& out) {
  const long offset = std::ftell(file_);
  std::uint32_t topic_size = 0;
  const std::size_t got = std::fread(&topic_size, 1, 4, file_);
  if (got == 0 && std::feof(file_)) return false;
  const auto fail = [&](const char* what) {
    return RecordingError(path_ + ": record " + std::to_string(index_) + " at byte " +
                          std::to_string(offset) + ": " + what);
  };
  const auto get = [&](void* p, std::size_t n, const char* what) {
    if (std::fread(p, 1, n, file_) != n) throw fail(what);
  };
  if (got != 4) throw fail("truncated topic length");
  if (topic_size == 0 || topic_size > 255) throw fail("bad topic length");
  out.topic.resize(topic_size);
  get(out.topic.data(), topic_size, "truncated topic");
  std::uint32_t type_size = 0;
  get(&type_size, 4, "truncated type length");
  if (type_size == 0 || type_size > 255) throw fail("bad type length");
  out.type.resize(type_size);
  get(out.type.data(), type_size, "truncated type");
  get(&out.taken_ns, 8, "truncated time stamp");
  std::uint32_t size = 0;
  get(&size, 4, "truncated sample size");
  if (size > kMaxRecord) throw fail("sample size beyond 16 MiB");
  out.cdr.resize(size);
  get(out.cdr.data(), size, "truncated sample");
  ++index_;
  return true;
}

}  // namespace stance::bus
