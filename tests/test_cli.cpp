// The command-line tool as a user runs it: help, version, bad input, results, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {
int run(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(BALEKA_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string s;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) s += buf;
  const int rc = pclose(p);
  if (out) *out = s;
  return WEXITSTATUS(rc);
}
std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Cli, HelpAndVersion) {
  std::string out;
  EXPECT_EQ(run("--help", &out), 0);
  EXPECT_NE(out.find("usage: baleka"), std::string::npos);
  EXPECT_EQ(run("--version", &out), 0);
  EXPECT_NE(out.find("MuJoCo 2.2.2"), std::string::npos);
  EXPECT_EQ(run("drop --help", &out), 0);
  EXPECT_NE(out.find("--height"), std::string::npos);
}

TEST(Cli, BadUsageExitsTwo) {
  std::string out;
  EXPECT_EQ(run("", &out), 2);
  EXPECT_EQ(run("frobnicate", &out), 2);
  EXPECT_EQ(run("drop --height banana", &out), 2);
  EXPECT_NE(out.find("--height: not a number"), std::string::npos);
  EXPECT_EQ(run("drop --height 5", &out), 2);
  EXPECT_EQ(run("drop --nope", &out), 2);
}

TEST(Cli, DropWritesResultsDeterministically) {
  const auto dir = std::filesystem::temp_directory_path() / "baleka_cli_test";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("drop --height 0.3 --duration 1 --out " + (dir / "a").string(), &out), 0) << out;
  ASSERT_EQ(run("drop --height 0.3 --duration 1 --out " + (dir / "b").string(), &out), 0) << out;
  const std::string a = slurp((dir / "a" / "trajectory.csv").string());
  EXPECT_EQ(a, slurp((dir / "b" / "trajectory.csv").string()));
  EXPECT_EQ(slurp((dir / "a" / "summary.json").string()),
            slurp((dir / "b" / "summary.json").string()));
  // 1 s at 200 Hz plus the header.
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 201);
  EXPECT_NE(out.find("touchdown"), std::string::npos);
  EXPECT_NE(out.find("body hit floor     no"), std::string::npos);
  std::filesystem::remove_all(dir);
}
