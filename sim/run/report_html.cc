#include "sim/run/report_html.h"

#include <algorithm>
#include <cmath>

#include "voxel/support/format.h"
#include "voxel/support/xml_escape.h"

namespace jointsynth {

void HtmlPageHead(std::ostream& h, const std::string& title) {
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << XmlEscape(title) << "</title>\n<style>\n"
    << "*{box-sizing:border-box}\n"
    << "body{font-family:system-ui,-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;margin:0 auto;"
       "max-width:1180px;padding:16px 24px;color:#222;line-height:1.45}\n"
    << "h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.15em;margin:1.4em 0 .4em;border-bottom:1px solid #ccc}\n"
    << "h1,h2,p,li,figcaption,td,th,code{overflow-wrap:anywhere}\n"
    << ".sub{color:#555;margin:0 0 .8em}.note{color:#555;font-size:.9em}\n"
    << ".top{display:flex;flex-wrap:wrap;gap:24px;align-items:flex-start}.top>div,.top>figure{flex:1 1 380px;min-width:0}\n"
    << "figure{margin:0 0 12px 0}figure img{max-width:100%;height:auto;border:1px solid #ddd;background:#fff}\n"
    << "figcaption{font-size:.9em;color:#444;max-width:640px}\n"
    << "table{border-collapse:collapse;font-size:.9em}td,th{padding:2px 8px;text-align:right;"
       "border-bottom:1px solid #eee}th{background:#f3f3f3}\n"
    << ".scroll{overflow-x:auto;max-width:100%}.scroll td,.scroll th{white-space:nowrap}\n"
    << "table.kv td:first-child{text-align:left;color:#444}table.kv td:last-child{font-weight:600}\n"
    << "table.kv td.weak{font-weight:400;color:#777}\n"
    << "tr.bad td{color:#a00}.plots img{width:100%;max-width:1150px}a{color:#1558b0}\n"
    << ".verdict{border-left:6px solid #888;padding:8px 14px;background:#f6f6f6;margin:.6em 0 1em}\n"
    << ".verdict.good{border-color:#2e7d32;background:#eef7ee}.verdict.caution{border-color:#b26a00;"
       "background:#fdf5e6}.verdict.poor{border-color:#b71c1c;background:#fbeeee}\n"
    << "#trust{border:1px solid #ddd;padding:6px 12px;margin:1em 0;background:#fcfcfc}\n"
    << "#trust table{width:100%}#trust td{text-align:left;vertical-align:top}\n"
    << "#trust td.mark{width:6.5em;font-weight:600}td.good{color:#2e7d32}td.caution{color:#b26a00}"
       "td.poor{color:#b71c1c}\n"
    << "</style>\n</head>\n<body>\n";
}

void HtmlPageEnd(std::ostream& h) {
  h << "<p class=\"note\">Made by jointsynth from this folder's files; every link is relative, so the folder "
       "can be moved or shared as a whole.</p>\n</body>\n</html>\n";
}

std::string_view TrustName(Trust level) {
  switch (level) {
    case Trust::kGood: return "good";
    case Trust::kCaution: return "caution";
    case Trust::kPoor: return "poor";
  }
  return "poor";
}

void HtmlTrustPanel(std::ostream& h, const std::string& heading, const std::vector<TrustItem>& items) {
  Trust worst = Trust::kGood;
  for (const TrustItem& item : items) worst = std::max(worst, item.level);
  h << "<div id=\"trust\">\n<h2 style=\"margin-top:.3em\">" << XmlEscape(heading) << ": <span class=\""
    << TrustName(worst) << "\">" << (worst == Trust::kGood ? "no concerns found"
                                     : worst == Trust::kCaution ? "read with caution"
                                                                : "some results are poorly defined")
    << "</span></h2>\n<table>\n";
  for (const TrustItem& item : items)
    h << "<tr><td class=\"mark " << TrustName(item.level) << "\">" << TrustName(item.level) << "</td><td><b>"
      << item.what << "</b>: " << item.detail << "</td></tr>\n";
  h << "</table>\n</div>\n";
}

std::string HtmlLink(const Present& present, const std::string& rel, const std::string& text) {
  return present(rel) ? "<a href=\"" + XmlEscape(rel) + "\">" + XmlEscape(text) + "</a>" : std::string();
}

void HtmlFigure(std::ostream& h, const Present& present, const std::string& svg, const std::string& png,
                const std::string& alt, const std::string& caption_html) {
  const bool has_svg = !svg.empty() && present(svg), has_png = !png.empty() && present(png);
  if (!has_svg && !has_png) return;
  h << "<figure><img src=\"" << XmlEscape(has_svg ? svg : png) << "\" alt=\"" << XmlEscape(alt) << "\"><figcaption>"
    << caption_html;
  std::string links;
  if (has_svg) links += HtmlLink(present, svg, "SVG");
  if (has_png) links += (links.empty() ? "" : " &middot; ") + HtmlLink(present, png, "PNG");
  h << " " << links << "</figcaption></figure>\n";
}

std::string HtmlNumber(double value, int decimals) {
  if (!std::isfinite(value)) return "&ndash;";
  return FormatFixed(value, decimals);
}

}  // namespace jointsynth
