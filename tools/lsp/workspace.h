// What the server knows beyond one document: the settings (robot model,
// skill folders), the open documents, and caches of the robot models and
// skill-library files read from disk. It turns a document into the input of
// one analysis: the robot chosen by the document's `// robot:` directive,
// else the workspace setting, else moro (a ROBO.INI path is relative to the
// document's folder); the skills of stdlib_skills/ and the configured folders,
// with the unsaved text of open skill files and without the document itself.
// Watched-file events drop the caches they concern.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tools/lsp/analysis.h"
#include "tools/lsp/document.h"

namespace ilmr::lsp {

struct Settings {
  std::string robot;                       // empty: moro
  std::vector<std::string> skill_folders;  // absolute, or relative to the root
  bool stdlib = true;                      // load <data dir>/stdlib_skills
  std::string data_dir;                    // where stdlib_skills/ lives
};

struct OpenDocument {
  Document doc;
  std::unique_ptr<Analysis> analysis;  // null when the text changed since
  bool published = false;              // its diagnostics were pushed since the last change
  uint64_t serial = 0;                 // which analysis (the pull result id)
};

class Workspace {
 public:
  Settings settings;
  std::string root;  // the workspace folder, or empty

  std::map<std::string, OpenDocument>& Documents() { return docs_; }
  OpenDocument* Find(const std::string& uri);

  // The analysis of `uri`'s current text, made now when it is stale; nullptr
  // when the document is not open.
  Analysis* Analyzed(const std::string& uri);
  // Marks every open document stale (settings or watched files changed).
  void InvalidateAll();
  // A file changed on disk: forget what was cached of it.
  void FileChanged(const std::string& path);

  // True when `path` is a `.ilmr` file directly inside one of the skill folders.
  bool InSkillFolder(const std::string& path) const;
  // The skill folders in load order (stdlib first), absolute.
  std::vector<std::string> SkillFolders() const;
  // The path of a document's URI, or the URI itself for untitled documents.
  static std::string DocPath(const std::string& uri);

 private:
  AnalysisInput Input(const Document& doc);
  void AddModel(AnalysisInput& in, const std::string& doc_path, std::string_view text);
  const std::vector<std::string>& FolderFiles(const std::string& folder);
  std::string FileText(const std::string& path);

  struct CachedModel {
    std::optional<RobotModel> model;
    std::vector<Diagnostic> problems;
  };
  std::map<std::string, OpenDocument> docs_;
  std::map<std::string, CachedModel> models_;
  std::map<std::string, std::vector<std::string>> folder_files_;
  std::map<std::string, std::string> file_texts_;
  uint64_t serial_ = 0;
};

}  // namespace ilmr::lsp
