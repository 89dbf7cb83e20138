// Settings, open documents and the disk caches of the server (workspace.h).
#include "tools/lsp/workspace.h"

#include <algorithm>
#include <filesystem>

#include "frontend/lexer_directive.h"
#include "grammar/files.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "tools/lsp/uri.h"

namespace ilmr::lsp {
namespace fs = std::filesystem;
namespace {

std::string Absolute(const std::string& path, const std::string& base) {
  fs::path p(path);
  if (p.is_relative() && !base.empty()) p = fs::path(base) / p;
  p = p.lexically_normal();
  // `skills/` and `skills` are one folder.
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
  return p.string();
}

}  // namespace

std::string Workspace::DocPath(const std::string& uri) {
  auto p = UriToPath(uri);
  return p ? *p : uri;
}

OpenDocument* Workspace::Find(const std::string& uri) {
  auto it = docs_.find(uri);
  return it == docs_.end() ? nullptr : &it->second;
}

Analysis* Workspace::Analyzed(const std::string& uri) {
  OpenDocument* d = Find(uri);
  if (!d) return nullptr;
  if (!d->analysis) {
    d->analysis = Analyze(Input(d->doc));
    d->serial = ++serial_;
  }
  return d->analysis.get();
}

void Workspace::InvalidateAll() {
  for (auto& [uri, d] : docs_) {
    d.analysis.reset();
    d.published = false;
  }
}

void Workspace::FileChanged(const std::string& path) {
  models_.clear();
  folder_files_.clear();
  file_texts_.erase(path);
  InvalidateAll();
}

std::vector<std::string> Workspace::SkillFolders() const {
  std::vector<std::string> out;
  if (settings.stdlib && !settings.data_dir.empty()) {
    out.push_back(Absolute("stdlib_skills", settings.data_dir));
  }
  for (const auto& f : settings.skill_folders) out.push_back(Absolute(f, root));
  return out;
}

bool Workspace::InSkillFolder(const std::string& path) const {
  std::string dir = fs::path(path).lexically_normal().parent_path().string();
  for (const auto& f : SkillFolders()) {
    if (f == dir) return true;
  }
  return false;
}

const std::vector<std::string>& Workspace::FolderFiles(const std::string& folder) {
  auto it = folder_files_.find(folder);
  if (it != folder_files_.end()) return it->second;
  auto listed = FilesIn(folder, ".ilmr");  // a folder that cannot be read has no files
  std::vector<std::string> files = listed ? std::move(*listed) : std::vector<std::string>{};
  for (std::string& f : files) f = fs::path(f).lexically_normal().string();
  std::sort(files.begin(), files.end());
  return folder_files_[folder] = std::move(files);
}

std::string Workspace::FileText(const std::string& path) {
  for (auto& [uri, d] : docs_) {
    if (DocPath(uri) == path) return std::string(d.doc.Text());
  }
  auto it = file_texts_.find(path);
  if (it != file_texts_.end()) return it->second;
  auto text = ReadFile(path);
  return file_texts_[path] = text ? std::move(*text) : std::string();
}

void Workspace::AddModel(AnalysisInput& in, const std::string& doc_path, std::string_view text) {
  std::string robot = LeadingDirective(text, "robot");
  if (robot.empty()) robot = settings.robot;
  if (robot.empty()) robot = kDefaultRobot;
  std::string key = robot;
  if (!BundledRobotText(robot) && robot.find_first_of("/.") != std::string::npos) {
    std::string base =
        fs::path(doc_path).is_absolute() ? fs::path(doc_path).parent_path().string() : root;
    key = Absolute(robot, base);
  }
  auto it = models_.find(key);
  if (it == models_.end()) {
    SourceManager sm;
    DiagnosticEngine diags;
    CachedModel m;
    m.model = LoadRobotModel(key, sm, diags);
    for (Diagnostic d : diags.All()) {
      if (d.range.Valid()) {
        LineCol lc = sm.Begin(d.range);
        d.message =
            fmt::format("{}:{}:{}: {}", sm.File(d.range.file).Name(), lc.line, lc.col, d.message);
      }
      d.range = {};
      d.notes.clear();
      d.fixit.reset();
      m.problems.push_back(std::move(d));
    }
    it = models_.emplace(key, std::move(m)).first;
  }
  in.robot = robot;
  in.model = it->second.model;
  in.model_problems = it->second.problems;
}

AnalysisInput Workspace::Input(const Document& doc) {
  AnalysisInput in;
  in.path = DocPath(doc.Uri());
  in.text = doc.Text();
  AddModel(in, in.path, doc.Text());
  std::string self = fs::path(in.path).lexically_normal().string();
  for (const auto& folder : SkillFolders()) {
    for (const auto& file : FolderFiles(folder)) {
      if (file == self) continue;
      in.library.push_back({file, FileText(file)});
    }
  }
  return in;
}

}  // namespace ilmr::lsp
