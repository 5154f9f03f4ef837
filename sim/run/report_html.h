#pragma once
// The pieces the three result pages share (a run's index.html, sim/run/run_page.h; a map's,
// sim/rom/rom_page.h; an in-vivo comparison's, sim/invivo/invivo_report.h): one style sheet, the
// head, the "how much to trust this" panel, figures with their download links, and the numbers as
// people read them.
//
// Every page is self-contained: inline CSS, relative links only, nothing loaded from the network.
// Text never leaves its box: long words wrap (overflow-wrap), wide tables scroll inside their own
// box, images scale to their column (the browser test tests/tools/report_e2e checks every element's
// bounding box).

#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace jointsynth {

/// Writes the page's head (title, viewport, the style sheet) and opens <body>.
void HtmlPageHead(std::ostream& h, const std::string& title);
/// Closes the page: a footer note and </body></html>.
void HtmlPageEnd(std::ostream& h);

/// How one check of a result came out.
enum class Trust { kGood, kCaution, kPoor };

/// One line of a trust panel: a verdict, what was checked (HTML, already escaped) and the numbers.
struct TrustItem {
  Trust level = Trust::kGood;
  std::string what;    // e.g. "Axis dispersion"
  std::string detail;  // e.g. "60.6&deg; RMS between the step-to-step axes and the fitted one: ..."
};

/// The panel (id "trust"): a heading, then one row per item with its level's mark and colour, the
/// worst level first in the heading ("How much to trust this: poorly defined").
void HtmlTrustPanel(std::ostream& h, const std::string& heading, const std::vector<TrustItem>& items);
/// "good", "caution" or "poor".
std::string_view TrustName(Trust level);

/// Whether a file of the page's folder was written (a relative path such as "plots/dofs.svg").
using Present = std::function<bool(const std::string&)>;
/// <a href="rel">text</a> when present(rel), else "".
std::string HtmlLink(const Present& present, const std::string& rel, const std::string& text);
/// A figure showing `svg` (or `png` when the SVG is missing), its caption (HTML) and its download
/// links; nothing when neither is present.
void HtmlFigure(std::ostream& h, const Present& present, const std::string& svg, const std::string& png,
                const std::string& alt, const std::string& caption_html);

/// A number for people: `decimals` digits after the point, "&ndash;" when not finite; −0 prints 0.
std::string HtmlNumber(double value, int decimals);

}  // namespace jointsynth
