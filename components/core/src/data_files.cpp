#include "stance/core/data_files.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

namespace stance {
namespace {

bool IsDirectory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

/// The running program's folder ("" when /proc is not mounted).
std::string ProgramDir() {
  char buffer[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) return "";
  const std::string exe(buffer, static_cast<std::size_t>(n));
  const std::size_t slash = exe.rfind('/');
  return slash == std::string::npos ? "" : exe.substr(0, slash);
}

}  // namespace

std::string DataDir() {
  if (const char* env = std::getenv("STANCE_DATA_DIR"); env && *env) return env;
  const std::string dir = ProgramDir();
  if (!dir.empty()) {
    const std::string beside = dir + "/../share/stance";
    if (IsDirectory(beside)) return beside;
  }
  return STANCE_INSTALL_DATADIR;
}

std::string DataFile(const std::string& relative) { return DataDir() + "/" + relative; }

}  // namespace stance
