// The layering rule of docs/code_layout.md, checked on the source tree: every C++ file lies in a
// folder of the page's table, and every #include of a project file goes to the file's own folder
// or to a folder the table says it may include. Libraries never include a program; programs never
// include one another. The table is read from the page itself, so the page cannot drift from the
// check. Named layout.<Suite>.<Test> in ctest.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#ifndef RDV_SOURCE_DIR
#error "RDV_SOURCE_DIR must be defined by the build"
#endif

namespace {

namespace fs = std::filesystem;

struct Folder {
  std::string path;  ///< relative, with a trailing '/', e.g. "planner/solver/"
  std::string kind;  ///< library, program, generated, tests
  std::vector<std::string> may_include;
};

struct Table {
  std::vector<Folder> folders;
  /// The folder `rel` (a file's path relative to the root) lies in: the longest matching prefix.
  const Folder* folder_of(const std::string& rel) const {
    const Folder* best = nullptr;
    for (const auto& f : folders)
      if (rel.rfind(f.path, 0) == 0 && (!best || f.path.size() > best->path.size())) best = &f;
    return best;
  }
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> backticked(const std::string& cell) {
  std::vector<std::string> out;
  static const std::regex tick("`([^`]+)`");
  for (std::sregex_iterator it(cell.begin(), cell.end(), tick), end; it != end; ++it) out.push_back((*it)[1]);
  return out;
}

/// The rows of the table headed `| folder | kind | holds | may include |`.
Table parse_table(const std::string& page) {
  Table t;
  std::istringstream in(page);
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.rfind("| folder | kind |", 0) == 0) {
      in_table = true;
      continue;
    }
    if (!in_table) continue;
    if (line.rfind("|", 0) != 0) break;
    if (line.rfind("|---", 0) == 0) continue;
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    std::string cell;
    while (std::getline(row, cell, '|')) cells.push_back(cell);
    if (cells.size() < 4) continue;
    const auto names = backticked(cells[0]);
    if (names.size() != 1) continue;
    Folder f;
    f.path = names[0];
    f.kind = cells[1];
    f.kind.erase(std::remove(f.kind.begin(), f.kind.end(), ' '), f.kind.end());
    f.may_include = backticked(cells[3]);
    t.folders.push_back(std::move(f));
  }
  return t;
}

struct Include {
  std::string file;  ///< relative path of the including file
  int line = 0;
  std::string target;  ///< relative path of the included project file (or "idl/<stem>" for generated types)
  std::string text;    ///< what the directive names
};

bool is_source(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".cpp" || e == ".hpp" || e == ".h" || e == ".cxx" || e == ".cc";
}

bool skipped_dir(const std::string& name) {
  return name == ".git" || name == "out" || name == "docs" || name == "scenarios" || name.rfind("build", 0) == 0;
}

std::vector<std::string> source_files(const fs::path& root) {
  std::vector<std::string> out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && skipped_dir(it->path().filename().string())) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && is_source(it->path())) out.push_back(fs::relative(it->path(), root).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Every #include of a project file: relative to the including file, then in every include/
/// folder of the tree; an include named after an IDL file of idl/ is that generated type's.
std::vector<Include> project_includes(const fs::path& root, const std::vector<std::string>& files) {
  std::vector<fs::path> include_dirs;
  std::set<std::string> idl_stems;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && skipped_dir(name)) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory() && name == "include") include_dirs.push_back(it->path());
    if (it->is_regular_file() && it->path().extension() == ".idl" &&
        fs::relative(it->path(), root).generic_string().rfind("idl/", 0) == 0)
      idl_stems.insert(it->path().stem().string());
  }
  static const std::regex directive(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  std::vector<Include> out;
  for (const auto& rel : files) {
    std::istringstream in(read(root / rel));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (!std::regex_search(line, m, directive)) continue;
      const std::string name = m[1];
      std::optional<fs::path> hit;
      const fs::path local = (root / rel).parent_path() / name;
      if (fs::exists(local)) hit = local;
      for (const auto& d : include_dirs)
        if (!hit && fs::exists(d / name)) hit = d / name;
      if (hit) {
        out.push_back({rel, n, fs::relative(fs::weakly_canonical(*hit), fs::weakly_canonical(root)).generic_string(), name});
        continue;
      }
      std::string stem = fs::path(name).stem().string();
      if (stem.size() > 11 && stem.compare(stem.size() - 11, 11, "PubSubTypes") == 0) stem.resize(stem.size() - 11);
      if (idl_stems.count(stem)) out.push_back({rel, n, "idl/" + name, name});
    }
  }
  return out;
}

struct Report {
  std::vector<std::string> unplaced;    ///< files in no folder of the table
  std::vector<std::string> violations;  ///< "file:line: includes X (folder F), which folder G may not include"
  std::map<std::pair<std::string, std::string>, int> edges;  ///< folder -> folder include counts
};

Report check(const fs::path& root, const Table& t) {
  Report r;
  const auto files = source_files(root);
  for (const auto& f : files)
    if (!t.folder_of(f)) r.unplaced.push_back(f);
  for (const auto& inc : project_includes(root, files)) {
    const Folder* from = t.folder_of(inc.file);
    const Folder* to = t.folder_of(inc.target);
    if (!from || !to || from == to) continue;
    ++r.edges[{from->path, to->path}];
    const bool allowed = from->kind == "tests" ||
                         std::find(from->may_include.begin(), from->may_include.end(), to->path) != from->may_include.end();
    if (!allowed)
      r.violations.push_back(inc.file + ":" + std::to_string(inc.line) + ": includes \"" + inc.text + "\" (" + to->path +
                             ", a " + to->kind + "), which " + from->path + " (a " + from->kind + ") may not include");
  }
  return r;
}

Table project_table() { return parse_table(read(fs::path(RDV_SOURCE_DIR) / "docs" / "code_layout.md")); }

TEST(Layout, TheTableOfDocsCodeLayoutHasEveryFolderAndLibrariesIncludeNoProgram) {
  const Table t = project_table();
  ASSERT_GE(t.folders.size(), 14u) << "docs/code_layout.md: the table | folder | kind | holds | may include |";
  std::set<std::string> paths;
  for (const auto& f : t.folders) {
    EXPECT_TRUE(paths.insert(f.path).second) << f.path << " listed twice";
    EXPECT_TRUE(f.kind == "library" || f.kind == "program" || f.kind == "generated" || f.kind == "tests")
        << f.path << ": kind " << f.kind;
    EXPECT_TRUE(fs::is_directory(fs::path(RDV_SOURCE_DIR) / f.path)) << f.path << " is not a folder";
    for (const auto& m : f.may_include) {
      const auto it = std::find_if(t.folders.begin(), t.folders.end(), [&](const Folder& g) { return g.path == m; });
      ASSERT_NE(it, t.folders.end()) << f.path << " may include " << m << ", which is not in the table";
      if (f.kind == "library" || f.kind == "generated") {
        EXPECT_TRUE(it->kind == "library" || it->kind == "generated") << "library " << f.path << " may include program " << m;
      }
      if (f.kind == "program") {
        EXPECT_NE(it->kind, "program") << "program " << f.path << " may include program " << m;
      }
    }
  }
}

TEST(Layout, EveryIncludeFollowsTheTable) {
  const Table t = project_table();
  const Report r = check(RDV_SOURCE_DIR, t);
  for (const auto& f : r.unplaced) ADD_FAILURE() << f << " lies in no folder of docs/code_layout.md's table";
  for (const auto& v : r.violations) ADD_FAILURE() << v;
  // The include graph between folders, for the reader of the test's output.
  int library_to_program = 0;
  for (const auto& [edge, n] : r.edges) {
    std::cout << "  " << edge.first << " -> " << edge.second << "  (" << n << " includes)\n";
    const Folder* a = t.folder_of(edge.first);
    const Folder* b = t.folder_of(edge.second);
    library_to_program += a->kind == "library" && b->kind == "program";
  }
  std::cout << r.edges.size() << " folder-to-folder edges, " << r.violations.size() << " violations, "
            << library_to_program << " from a library into a program\n";
  EXPECT_EQ(library_to_program, 0);
  EXPECT_GT(r.edges.size(), 15u);
}

/// The check itself: a small tree with a library that includes a program's header, and a
/// program that includes another program's, gives exactly those two violations.
TEST(Layout, TheCheckFindsALibraryIncludingAProgram) {
  const fs::path root = fs::temp_directory_path() / ("rdv_layout_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto write = [&](const std::string& rel, const std::string& text) {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel) << text;
  };
  write("lib/include/rdv/lib/a.hpp", "#pragma once\n#include <vector>\n");
  write("lib/src/a.cpp", "#include \"rdv/lib/a.hpp\"\n#include \"../../app/main_support.hpp\"\n");
  write("app/main_support.hpp", "#pragma once\n#include \"rdv/lib/a.hpp\"\n");
  write("app/main.cpp", "#include \"main_support.hpp\"\n#include \"../tool/tool.hpp\"\n");
  write("tool/tool.hpp", "#pragma once\n");
  write("stray/x.cpp", "int x;\n");
  const Table t = parse_table(
      "| folder | kind | holds | may include |\n|---|---|---|---|\n"
      "| `lib/` | library | a library | |\n| `app/` | program | a program | `lib/` |\n"
      "| `tool/` | program | another | `lib/` |\n");
  const Report r = check(root, t);
  fs::remove_all(root);
  ASSERT_EQ(r.violations.size(), 2u);
  EXPECT_EQ(r.violations[0], "app/main.cpp:2: includes \"../tool/tool.hpp\" (tool/, a program), which app/ (a program) may not include");
  EXPECT_EQ(r.violations[1], "lib/src/a.cpp:2: includes \"../../app/main_support.hpp\" (app/, a program), which lib/ (a library) may not include");
  ASSERT_EQ(r.unplaced.size(), 1u);
  EXPECT_EQ(r.unplaced[0], "stray/x.cpp");
}

}  // namespace
