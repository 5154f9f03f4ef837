#pragma once
// Loading a back end's shared library on first use (dlopen), so that a command which never renders
// or encodes does not pay for loading it: OSMesa pulls in LLVM, and FFmpeg its codecs. Linked
// normally, the two took about 100 ms of every process's start-up, `jointsynth --version` included
// (measured: an empty program linked with -lOSMesa starts in 52 ms, with FFmpeg's four libraries in
// 52 ms, against 2 ms for one linked with neither).
//
// The library is named by its SONAME (the build's CMake reads it from the library it found, see
// bridge/render/CMakeLists.txt), so the dynamic loader's own search finds the installed package.
// Symbols are resolved once into a table of function pointers whose types come from the library's
// own headers (decltype of the declared function), so a signature mismatch cannot compile.

#include <initializer_list>
#include <string>
#include <vector>

#include "voxel/base/error.h"

namespace jointsynth {

/// dlopen(soname, RTLD_NOW | RTLD_LOCAL); never closed (the library stays for the process's life).
/// An Error naming the library and `what` needs it ("the renderer", "MP4 encoding") otherwise.
Expected<void*> OpenSharedLibrary(const std::string& soname, const std::string& what);

/// dlsym(handle, name), or an Error naming the symbol and the library.
Expected<void*> FindSymbol(void* handle, const std::string& name, const std::string& soname);

/// A back end's libraries, opened together; Find looks a symbol up in each in turn.
struct SharedLibraries {
  std::vector<std::string> sonames;
  std::vector<void*> handles;
  Expected<void*> Find(const char* name) const;
};
Expected<SharedLibraries> OpenSharedLibraries(std::initializer_list<const char*> sonames, const std::string& what);

}  // namespace jointsynth

// A back end's table of entry points, one field per function of an X-macro list, each typed from the
// library's own header (a signature mismatch cannot compile):
//   struct Api { MY_FUNCTIONS(JOINTSYNTH_SHARED_FIELD) };
// and, inside a function returning an Expected, with `api` and `libraries` (SharedLibraries) in
// scope, MY_FUNCTIONS(JOINTSYNTH_SHARED_RESOLVE) fills it or returns the first missing symbol's Error.
#define JOINTSYNTH_SHARED_FIELD(f) decltype(&::f) f = nullptr;
#define JOINTSYNTH_SHARED_RESOLVE(f)                                            \
  if (::jointsynth::Expected<void*> symbol = libraries.Find(#f); !symbol.ok()) \
    return symbol.error();                                                      \
  else                                                                          \
    api.f = reinterpret_cast<decltype(&::f)>(*symbol);
