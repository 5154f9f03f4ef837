#include "bridge/render/shared_library.h"

#include <dlfcn.h>

namespace jointsynth {

Expected<void*> OpenSharedLibrary(const std::string& soname, const std::string& what) {
  dlerror();
  void* handle = dlopen(soname.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    return Error{soname, 0, "library", what + " needs it, and it could not be loaded: " + (why ? why : "unknown reason")};
  }
  return handle;
}

Expected<void*> FindSymbol(void* handle, const std::string& name, const std::string& soname) {
  dlerror();
  void* symbol = dlsym(handle, name.c_str());
  const char* why = dlerror();
  if (why || !symbol) return Error{soname, 0, name, std::string("symbol not found: ") + (why ? why : "null")};
  return symbol;
}

Expected<void*> SharedLibraries::Find(const char* name) const {
  for (size_t i = 0; i < handles.size(); ++i)
    if (Expected<void*> symbol = FindSymbol(handles[i], name, sonames[i]); symbol.ok()) return symbol;
  std::string where;
  for (const std::string& soname : sonames) where += (where.empty() ? "" : ", ") + soname;
  return Error{sonames.empty() ? "" : sonames.front(), 0, name, "symbol not found in " + where};
}

Expected<SharedLibraries> OpenSharedLibraries(std::initializer_list<const char*> sonames, const std::string& what) {
  SharedLibraries libraries;
  for (const char* soname : sonames) {
    Expected<void*> handle = OpenSharedLibrary(soname, what);
    if (!handle.ok()) return handle.error();
    libraries.sonames.push_back(soname);
    libraries.handles.push_back(*handle);
  }
  return libraries;
}

}  // namespace jointsynth
