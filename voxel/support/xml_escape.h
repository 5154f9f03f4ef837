#pragma once
// Escaping text for XML/HTML attribute values and element text (.vtp/.pvd files, the run report).

#include <string>
#include <string_view>

namespace jointsynth {

/// `text` with & < > " replaced by &amp; &lt; &gt; &quot;; other bytes (UTF-8 included) unchanged.
/// Safe inside double-quoted attributes and element content. Never fails.
std::string XmlEscape(std::string_view text);

}  // namespace jointsynth
