// End-to-end: every input that once crashed torsomorph, reached the solver with nonsense or
// was silently accepted (kept in tests/data/bad_inputs/cases.json) is refused with exit 2,
// its file and location named, before any work and with nothing written.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "meshing/vtk_io.h"

#include "tests/command.h"

namespace torsomorph {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::CommandResult;

CommandResult run(const std::string& args) { return test::run_torsomorph(args); }


json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

using test::example;
using test::read_text;
using test::shell_arg;
using test::write_text;

// Renames a bone and everything named after it in template.json text, consistently.
std::string rename_bone(std::string text, const std::string& from, const std::string& to) {
  for (const std::string& suffix : {std::string("\""), std::string(".")}) {
    const std::string a = "\"" + from + suffix, b = "\"" + to + suffix;
    for (size_t k = text.find(a); k != std::string::npos; k = text.find(a, k + b.size())) text.replace(k, a.size(), b);
  }
  return text;
}

// Applies the JSON edits of one kept case to `j`; text and mesh edits are applied later.
void apply_json_edits(json& j, const json& edits) {
  for (const json& e : edits) {
    if (e.contains("set")) j[json::json_pointer(e["set"].get<std::string>())] = e["value"];
    if (e.contains("remove")) j.erase(e["remove"].get<std::string>().substr(1));
    if (e.contains("set_where")) {
      for (json& item : j[json::json_pointer(e["set_where"].get<std::string>())]) {
        if (item[e["key"].get<std::string>()] == e["equals"]) item[e["field"].get<std::string>()] = e["value"];
      }
    }
    if (e.contains("remove_where")) {
      json& a = j[json::json_pointer(e["remove_where"].get<std::string>())];
      json kept = json::array();
      for (const json& item : a) {
        if (item[e["key"].get<std::string>()] != e["equals"]) kept.push_back(item);
      }
      a = kept;
    }
  }
}

std::string apply_text_edits(std::string text, const json& edits) {
  for (const json& e : edits) {
    if (e.contains("text")) {
      const size_t k = text.find(e["text"].get<std::string>());
      EXPECT_NE(k, std::string::npos) << e.dump();
      if (k != std::string::npos) text.replace(k, e["text"].get<std::string>().size(), e["by"].get<std::string>());
    }
    if (e.contains("rename_bone")) text = rename_bone(text, e["rename_bone"], e["to"]);
  }
  return text;
}

// Sets one header word (UInt32) of the appended block of the first array named `array` in
// a VTK XML file, as a damaged byte would.
void set_vtk_header_word(const fs::path& file, const std::string& array, int word, std::uint32_t value) {
  std::string b = read_text(file);
  const size_t data = b.find('_', b.find("<AppendedData")) + 1;
  const size_t name = b.find("Name=\"" + array + "\"");
  ASSERT_NE(name, std::string::npos) << array;
  const size_t at = b.find("offset=\"", name) + 8;
  const size_t offset = std::stoul(b.substr(at, b.find('"', at) - at));
  for (int k = 0; k < 4; ++k) b[data + offset + 4 * static_cast<size_t>(word) + static_cast<size_t>(k)] = static_cast<char>((value >> (8 * k)) & 0xff);
  write_text(file, b);
}

void apply_mesh_edits(const fs::path& tpl, const json& edits) {
  const fs::path vtu = tpl / "tissue.vtu";
  for (const json& e : edits) {
    if (e.contains("vtk_header")) {
      set_vtk_header_word(tpl / e["vtk_header"].get<std::string>(), e["array"], e["word"], e["value"].get<std::uint32_t>());
      continue;
    }
    if (!e.contains("vtu_point") && !e.contains("vtu_tet") && !e.contains("vtu_swap") && !e.contains("vtu_mirror")) continue;
    torsomorph::TetGrid g = torsomorph::read_vtu(vtu);
    if (e.contains("vtu_swap")) {
      std::swap(g.tets(1, e["vtu_swap"].get<int>()), g.tets(2, e["vtu_swap"].get<int>()));
    } else if (e.contains("vtu_mirror")) {
      g.points.row(0) *= -1.0;
    } else if (e.contains("vtu_point")) {
      const double v = e["value"].is_string() ? std::numeric_limits<double>::quiet_NaN() : e["value"].get<double>();
      g.points(e["coordinate"].get<int>(), e["vtu_point"].get<int>()) = v;
    } else {
      g.tets(e["corner"].get<int>(), e["vtu_tet"].get<int>()) = e["value"].get<int>();
    }
    torsomorph::write_vtu(vtu, g);
  }
}

int partial_folders(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".partial-") != std::string::npos;
  return n;
}

class InputErrors : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("torsomorph_input_errors_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    const CommandResult r = run("template --quiet --resolution coarse --out " + shell_arg(*root_ / "template"));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static fs::path* root_;
};
fs::path* InputErrors::root_ = nullptr;

TEST_F(InputErrors, EveryKeptFailingInputIsRefusedWithItsFileAndLocationBeforeAnyWork) {
  const json kept = read_json(fs::path(TORSOMORPH_SOURCE_DIR) / "tests/data/bad_inputs/cases.json");
  ASSERT_GE(kept["cases"].size(), 25u);
  for (const json& c : kept["cases"]) {
    const std::string name = c["name"];
    SCOPED_TRACE(name);
    const fs::path dir = *root_ / name;
    fs::create_directories(dir);
    const bool is_template = c.value("template", false), is_params = c.value("params", false);
    std::string args;
    fs::path edited;
    if (is_template) {
      fs::copy(*root_ / "template", dir / "tpl", fs::copy_options::recursive);
      fs::remove(dir / "tpl" / ".torsomorph-result");
      json j = read_json(dir / "tpl/template.json");
      apply_json_edits(j, c["edits"]);
      write_text(dir / "tpl/template.json", apply_text_edits(j.dump(1), c["edits"]));
      apply_mesh_edits(dir / "tpl", c["edits"]);
      args = "fit " + shell_arg(example("rt_ll")) + " --template " + shell_arg(dir / "tpl");
      edited = dir / "tpl" / (c["expect"].get<std::string>().find("tissue.vtu") == 0 ? "tissue.vtu" : "template.json");
    } else if (is_params) {
      const CommandResult p = run("params");
      ASSERT_EQ(p.code, 0);
      json j = json::parse(p.output);
      apply_json_edits(j, c["edits"]);
      write_text(dir / "params.json", apply_text_edits(j.dump(1), c["edits"]));
      args = "fit " + shell_arg(example("rt_ll")) + " --params " + shell_arg(dir / "params.json");
      edited = dir / "params.json";
    } else {
      json j = read_json(example("rt_ll"));
      apply_json_edits(j, c["edits"]);
      write_text(dir / "case.json", apply_text_edits(j.dump(1), c["edits"]));
      args = "fit " + shell_arg(dir / "case.json");
      edited = dir / "case.json";
    }
    const CommandResult r = run(args + " --out " + shell_arg(dir / "out"));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(c["expect"].get<std::string>()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(edited.filename().string()), std::string::npos) << "the file is named: " << r.output;
    EXPECT_EQ(r.output.find("solving"), std::string::npos) << "refused before the solve: " << r.output;
    EXPECT_LT(r.output.size(), 600u) << "one clear message: " << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
    EXPECT_FALSE(fs::exists(dir / "out.not-converged"));
    EXPECT_EQ(partial_folders(dir), 0);
  }
}

TEST_F(InputErrors, OutputFoldersThatAreNotResultsAreRefusedBeforeAnyWorkAndKept) {
  const fs::path dir = *root_ / "out_checks";
  fs::create_directories(dir / "P");
  fs::copy_file(example("rt_ll"), dir / "P/case.json");
  const std::string fit = "fit " + shell_arg(dir / "P/case.json") + " --no-soft-tissue --resolution coarse";
  auto refused = [&](const std::string& out, const std::string& why) {
    const CommandResult r = run(fit + " --out " + out);
    EXPECT_EQ(r.code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << out << ": " << r.output;
    EXPECT_EQ(r.output.find("fit: template"), std::string::npos) << "refused before any work: " << r.output;
  };
  // The case's own folder: the case survives.
  refused(shell_arg(dir / "P"), "holds an input");
  EXPECT_EQ(read_text(dir / "P/case.json"), read_text(example("rt_ll")));
  // The template folder, and a folder of the user's.
  refused(shell_arg(*root_ / "template") + " --template " + shell_arg(*root_ / "template"), "holds an input");
  EXPECT_TRUE(fs::exists(*root_ / "template/template.json"));
  fs::create_directories(dir / "mine");
  write_text(dir / "mine/notes.txt", "precious");
  refused(shell_arg(dir / "mine"), "did not write");
  EXPECT_EQ(read_text(dir / "mine/notes.txt"), "precious");
  // A file, a file as parent, an empty name, '.', '..'.
  write_text(dir / "afile", "x");
  refused(shell_arg(dir / "afile"), "not a folder");
  refused(shell_arg(dir / "afile/res"), "is not a folder");
  refused("''", "empty");
  refused(".", "new folder");
  refused("..", "new folder");
  if (::geteuid() == 0) refused("/proc/self/res", "cannot");
  EXPECT_EQ(partial_folders(dir), 0);

  // A trailing slash names the folder; a second run replaces the first result.
  for (int i = 0; i < 2; ++i) {
    const CommandResult r = run(fit + " --quiet --out " + shell_arg(dir.string() + "/res/"));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  EXPECT_TRUE(fs::exists(dir / "res/metrics.json"));
  EXPECT_TRUE(fs::exists(dir / "res/.torsomorph-result"));
  // Once the user adds a file, the result is theirs.
  write_text(dir / "res/my_notes.md", "mine");
  refused(shell_arg(dir / "res"), "my_notes.md");
  EXPECT_TRUE(fs::exists(dir / "res/my_notes.md"));
  EXPECT_EQ(partial_folders(dir), 0);
}

TEST_F(InputErrors, SigtermOrSigintDuringAFitLeavesNoPartialFolder) {
  const fs::path dir = *root_ / "signals";
  fs::create_directories(dir);
  for (const auto& [sig, status] : {std::pair{"TERM", "status=143"}, std::pair{"INT", "status=130"}}) {
    // The signal comes once the fit handles signals (it blocks them for its signal thread:
    // a background job of a script starts with SIGINT ignored until then), 0.2 s later, into
    // the relaxation solver's fit, which takes over a second (a Newton fit may be done by then).
    const std::string handling = "for i in $(seq 400); do grep -q '^SigBlk:.*[1-9a-f]' /proc/$pid/status 2>/dev/null && break; sleep 0.025; done; sleep 0.2; ";
    const CommandResult r = run("fit " + shell_arg(example("rt_ll")) + " --solver relaxation --quiet --out " + shell_arg(dir / "res") + " & pid=$!; " +
                                handling + "kill -" + sig + " $pid; wait $pid 2>/dev/null; echo status=$?");
    EXPECT_NE(r.output.find(status), std::string::npos) << sig << ": killed by the signal (128 + n): " << r.output;
    EXPECT_FALSE(fs::exists(dir / "res"));
    EXPECT_EQ(partial_folders(dir), 0) << sig;
  }
  // A kill -9 while the files are written leaves a staging folder behind (made here as the
  // killed process would have left it); the next run beside it sweeps it.
  const CommandResult k = run("fit " + shell_arg(example("rt_ll")) + " --solver relaxation --quiet --out " + shell_arg(dir / "res") +
                       " & pid=$!; sleep 0.7; kill -KILL $pid; wait $pid 2>/dev/null; echo status=$?");
  EXPECT_NE(k.output.find("status=137"), std::string::npos) << k.output;
  fs::create_directories(dir / ".res.partial-999999999-1");
  write_text(dir / ".res.partial-999999999-1" / ".torsomorph-result", "{}");
  EXPECT_EQ(partial_folders(dir), 1);
  const CommandResult again = run("fit " + shell_arg(example("rt_ll")) + " --quiet --no-soft-tissue --resolution coarse --out " + shell_arg(dir / "res"));
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(partial_folders(dir), 0);
}

TEST_F(InputErrors, PathsOfAnyBytesWorkAndAreStoredEscaped) {
  const fs::path dir = *root_ / "caf\xe9";
  fs::create_directories(dir);
  fs::copy_file(example("frontal_only"), dir / "cas\xe9.json");
  const CommandResult r = run("fit " + shell_arg(dir / "cas\xe9.json") + " --quiet --no-soft-tissue --resolution coarse --out " + shell_arg(dir / "r\xe9s"));
  ASSERT_EQ(r.code, 0) << r.output;
  const json m = read_json(dir / "r\xe9s/metrics.json");
  EXPECT_NE(m["case"]["file"].get<std::string>().find("caf\\xE9/cas\\xE9.json"), std::string::npos) << m["case"]["file"];
}

TEST_F(InputErrors, FifosFoldersAndMissingFilesAreRefusedWithoutHanging) {
  const fs::path dir = *root_ / "special";
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo.json").c_str(), 0644), 0);
  const CommandResult fifo = run("fit " + shell_arg(dir / "fifo.json") + " --out " + shell_arg(dir / "a"));
  EXPECT_EQ(fifo.code, 2);
  EXPECT_NE(fifo.output.find("not a regular file"), std::string::npos) << fifo.output;
  const CommandResult folder = run("fit " + shell_arg(dir) + " --out " + shell_arg(dir / "b"));
  EXPECT_EQ(folder.code, 2);
  EXPECT_NE(folder.output.find("is a folder"), std::string::npos) << folder.output;
  const CommandResult params = run("fit " + shell_arg(example("rt_ll")) + " --params " + shell_arg(dir / "fifo.json") + " --out " + shell_arg(dir / "c"));
  EXPECT_EQ(params.code, 2);
  EXPECT_NE(params.output.find("not a regular file"), std::string::npos) << params.output;
  // A radiograph named by the case that is a FIFO would block the pictures after the solve.
  json c = read_json(example("rt_ll"));
  c["radiographs"]["frontal"]["image"] = "fifo.json";
  write_text(dir / "with_image.json", c.dump(1));
  const CommandResult image = run("fit " + shell_arg(dir / "with_image.json") + " --out " + shell_arg(dir / "e"));
  EXPECT_EQ(image.code, 2);
  EXPECT_NE(image.output.find("radiographs.frontal.image: names"), std::string::npos) << image.output;
  const CommandResult missing = run("fit " + shell_arg(dir / "nope.json") + " --out " + shell_arg(dir / "d"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("no such file"), std::string::npos) << missing.output;
  EXPECT_EQ(partial_folders(dir), 0);
}

TEST_F(InputErrors, CommandLineValuesAreCheckedWithHumanRanges) {
  const fs::path dir = *root_ / "cli";
  fs::create_directories(dir);
  for (const std::string& bad : {std::string("--max-tet-volume nan"), std::string("--max-tet-volume 1e-9"), std::string("--stature 1e308"),
                                 std::string("--age inf"), std::string("--kyphosis abc")}) {
    const CommandResult r = run("template --quiet " + bad + " --out " + shell_arg(dir / "tpl"));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.output;
    EXPECT_LT(r.output.size(), 200u) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(" to "), std::string::npos) << bad << ": the range is printed: " << r.output;
    EXPECT_FALSE(fs::exists(dir / "tpl"));
  }
  const CommandResult iters = run("demo --quiet --max-iterations 2.7 --out " + shell_arg(dir / "demo"));
  EXPECT_EQ(iters.code, 2) << iters.output;
  EXPECT_NE(iters.output.find("whole number"), std::string::npos) << iters.output;
}

TEST_F(InputErrors, ExampleCaseRefusesFoldersAndExistingFilesAndCreatesMissingFolders) {
  const fs::path dir = *root_ / "example_case";
  const CommandResult made = run("example-case rt_ll --out " + shell_arg(dir / "new/sub/case.json"));
  ASSERT_EQ(made.code, 0) << made.output;
  EXPECT_EQ(read_json(dir / "new/sub/case.json"), read_json(example("rt_ll")));
  write_text(dir / "mine.json", "{\"mine\": 1}");
  const CommandResult existing = run("example-case rt_ll --out " + shell_arg(dir / "mine.json"));
  EXPECT_EQ(existing.code, 2);
  EXPECT_NE(existing.output.find("--force"), std::string::npos) << existing.output;
  EXPECT_EQ(read_text(dir / "mine.json"), "{\"mine\": 1}");
  const CommandResult folder = run("example-case rt_ll --out " + shell_arg(dir / "new"));
  EXPECT_EQ(folder.code, 2);
  EXPECT_NE(folder.output.find("is a folder"), std::string::npos) << folder.output;
}

// One radiograph of an AASCE landmark CSV as a case, to look at a bench outlier by itself.
TEST_F(InputErrors, ExampleCaseWritesOneAasceRadiographAndBenchAasceFitsItWithAParamsFile) {
  const fs::path dir = *root_ / "example_aasce";
  fs::create_directories(dir);
  std::string csv = "image,width_px,height_px,cobb1_deg,cobb2_deg,cobb3_deg";
  for (int k = 0; k < 68; ++k) csv += ",u" + std::to_string(k) + ",v" + std::to_string(k);
  csv += "\nspine.jpg,800,2000,12,5,3";
  for (int v = 0; v < 17; ++v) {
    const double u = 400.0 + 20.0 * std::sin(0.3 * v), top = 100.0 + 110.0 * v;
    for (const auto& [du, dv] : {std::pair{-30.0, 0.0}, {30.0, 2.0}, {-30.0, 60.0}, {30.0, 62.0}})
      csv += "," + std::to_string(u + du) + "," + std::to_string(top + dv);
  }
  write_text(dir / "landmarks.csv", csv + "\n");
  const CommandResult made =
      run("example-case aasce --csv " + shell_arg(dir / "landmarks.csv") + " --line 2 --out " + shell_arg(dir / "case.json"));
  ASSERT_EQ(made.code, 0) << made.output;
  const json c = read_json(dir / "case.json");
  EXPECT_EQ(c["format"], "torsomorph-case/1");
  EXPECT_EQ(c["id"], "aasce-spine.jpg");
  EXPECT_EQ(c["vertebrae"].size(), 17u);
  EXPECT_NEAR(c["vertebrae"]["T1"]["frontal"]["center"][0].get<double>(), 400.0, 1e-4);
  const CommandResult fit = run("fit " + shell_arg(dir / "case.json") + " --quiet --no-soft-tissue --resolution coarse --out " +
                                shell_arg(dir / "fit"));
  EXPECT_EQ(fit.code, 0) << fit.output;
  const CommandResult missing =
      run("example-case aasce --csv " + shell_arg(dir / "landmarks.csv") + " --line 3 --out " + shell_arg(dir / "other.json"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("landmarks.csv: line 3: no radiograph on this line"), std::string::npos) << missing.output;
  const CommandResult no_csv = run("example-case aasce --line 2 --out " + shell_arg(dir / "other.json"));
  EXPECT_EQ(no_csv.code, 2);
  EXPECT_NE(no_csv.output.find("--csv"), std::string::npos) << no_csv.output;
  const CommandResult wrong_kind = run("example-case rt_ll --line 2 --out " + shell_arg(dir / "other.json"));
  EXPECT_EQ(wrong_kind.code, 2);
  EXPECT_NE(wrong_kind.output.find("aasce only"), std::string::npos) << wrong_kind.output;
  EXPECT_FALSE(fs::exists(dir / "other.json"));
  // The same CSV through bench --aasce, with a params file for every fit, and a bad one.
  write_text(dir / "params.json", R"({"format": "torsomorph-params/1", "solver": {"max_iterations": 50}})");
  const CommandResult bench = run("bench --aasce " + shell_arg(dir / "landmarks.csv") + " --resolution coarse --no-soft-tissue --params " +
                                  shell_arg(dir / "params.json") + " --results " + shell_arg(dir / "fits.csv"));
  EXPECT_EQ(bench.code, 0) << bench.output;
  EXPECT_NE(bench.output.find("converged 1, not converged 0"), std::string::npos) << bench.output;
  EXPECT_NE(read_text(dir / "fits.csv").find("spine.jpg,2,"), std::string::npos);
  write_text(dir / "bad.json", R"({"format": "torsomorph-params/1", "solver": {"projection": "flip"}})");
  const CommandResult bad = run("bench --aasce " + shell_arg(dir / "landmarks.csv") + " --params " + shell_arg(dir / "bad.json"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.json"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("solver.projection"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace torsomorph
