#pragma once
// Folders this build knows by its configuration: the checkout's data, the install prefix's and
// the web site scripts/web.sh builds. They live in one generated file (build_paths.cpp.in), not in
// compile definitions, so that a clone in another folder changes one tiny object: as a definition
// on a target, an absolute path put every file of that target in the compiler cache under a new
// key (the web build's command_line.cpp, 38 s, was compiled again in every clean clone).
namespace boldray::build {
const char* sourceDataDir();   // <checkout>/data
const char* installDataDir();  // <prefix>/share/boldray
const char* webSiteDir();      // <checkout>/build-web/site, or BOLDRAY_WEB_SITE at configure time
}  // namespace boldray::build
