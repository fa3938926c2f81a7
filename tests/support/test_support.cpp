#include "support/test_support.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace boldray::test {

std::string syntheticDataset(int dataset) {
  const std::filesystem::path dir =
      std::filesystem::path(testBinaryDir()) / "datasets" /
      (dataset ? "dataset" + std::to_string(dataset) : std::string("realistic"));
  if (!std::filesystem::exists(dir / "func.nii.gz"))
    throw std::runtime_error(dir.string() +
                             " is missing: ctest makes it first (the "
                             "make_synthetic_datasets fixture); a test run by hand needs it too");
  return dir.string();
}

engine::LoadOptions realisticModelLoad() {
  const std::string dir = syntheticDataset(kRealisticDataset);
  engine::LoadOptions load;
  load.anatPath = dir + "/anat.nii.gz";
  load.funcPath = dir + "/func.nii.gz";
  load.eventsPath = dir + "/events.tsv";
  load.glm = true;
  return load;
}

std::string scratchDir(const std::string& name) {
  // Prefixed with the running test's name: ctest runs tests in parallel processes.
  std::string owner = "none";
  if (const auto* info = testing::UnitTest::GetInstance()->current_test_info()) {
    owner = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : owner)
      if (c == '/') c = '_';
  }
  const std::filesystem::path dir =
      std::filesystem::path(testBinaryDir()) / "scratch" / owner / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::vector<std::uint8_t> encodeVoxels(const std::vector<double>& values, io::DataType type) {
  const int width = io::bytesPerVoxel(type);
  std::vector<std::uint8_t> bytes(values.size() * width);
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint8_t* p = bytes.data() + i * width;
    const double v = values[i];
    auto put = [&](auto x) { std::memcpy(p, &x, sizeof x); };
    switch (type) {
      case io::DataType::UInt8:
        put(static_cast<std::uint8_t>(v));
        break;
      case io::DataType::Int8:
        put(static_cast<std::int8_t>(v));
        break;
      case io::DataType::Int16:
        put(static_cast<std::int16_t>(v));
        break;
      case io::DataType::UInt16:
        put(static_cast<std::uint16_t>(v));
        break;
      case io::DataType::Int32:
        put(static_cast<std::int32_t>(v));
        break;
      case io::DataType::UInt32:
        put(static_cast<std::uint32_t>(v));
        break;
      case io::DataType::Float32:
        put(static_cast<float>(v));
        break;
      case io::DataType::Float64:
        put(v);
        break;
      case io::DataType::Int64:
        put(static_cast<std::int64_t>(v));
        break;
      case io::DataType::UInt64:
        put(static_cast<std::uint64_t>(v));
        break;
      default:  // complex and colour voxels are built by hand in their tests
        throw std::runtime_error("encodeVoxels: not a scalar type");
    }
  }
  return bytes;
}

void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string nibabelDataDir() {
  return "/usr/lib/python3/dist-packages/nibabel/tests/data";
}

namespace {
CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + command);
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
}  // namespace

nlohmann::json nibabelOracle(const std::string& path) {
  const CommandResult r =
      run("/usr/bin/python3 " + testSourceDir() + "/oracle/nibabel_oracle.py '" + path + "'");
  if (r.exitCode != 0)
    throw std::runtime_error("nibabel oracle failed on " + path + ": " + r.output);
  return nlohmann::json::parse(r.output);
}

nlohmann::json pythonOracle(const std::string& script, const std::string& args) {
  const CommandResult r =
      run("/usr/bin/python3 " + testSourceDir() + "/oracle/" + script + " " + args);
  if (r.exitCode != 0) throw std::runtime_error(script + " failed: " + r.output);
  return nlohmann::json::parse(r.output);
}

nlohmann::json nibabelOracleMany(const std::vector<std::string>& paths) {
  std::string command = "/usr/bin/python3 " + testSourceDir() + "/oracle/nibabel_oracle.py --many";
  for (const auto& p : paths) command += " '" + p + "'";
  const CommandResult r = run(command);
  if (r.exitCode != 0) throw std::runtime_error("nibabel oracle failed: " + r.output);
  return nlohmann::json::parse(r.output);
}

CommandResult runBoldray(const std::string& args) {
  return run(boldrayExecutable() + " " + args);
}

CommandResult runBoldrayWithEnvironment(const std::string& assignments, const std::string& args) {
  return run(assignments + " " + boldrayExecutable() + " " + args);
}

CommandResult runBoldrayInTerminal(const std::string& assignments, const std::string& args) {
  // `script -e` returns the command's status; the command goes through its shell, quoted once.
  std::string command = assignments + " " + boldrayExecutable() + " " + args;
  std::string quoted = "'";
  for (char c : command) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return run("script -qec " + quoted + "' /dev/null");
}

}  // namespace boldray::test
