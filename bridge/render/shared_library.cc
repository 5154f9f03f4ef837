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

}  // namespace jointsynth
