#include "eval/html_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "data/image_codec.h"

namespace tristereo {

namespace {

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = (static_cast<uint32_t>(bytes[i]) << 16) |
                       (i + 1 < bytes.size() ? static_cast<uint32_t>(bytes[i + 1]) << 8 : 0) |
                       (i + 2 < bytes.size() ? static_cast<uint32_t>(bytes[i + 2]) : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

// Text into HTML: the ids come from file names.
std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string metrics_cells(const DisparityMetrics& m) {
  return fmt::format("<td>{:.3f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td>",
                     m.epe, m.d1, m.bad2, m.px1, m.pixels);
}

// The curve and the oracle's as an SVG plot: kept share of pixels (x, 1 at the left) against
// the mean error (y).
std::string sparsification_svg(const ReportMethod& m) {
  const SparsificationCurve& c = m.sparsification;
  const double w = 360, h = 220, pad = 40;
  double top = 0;
  for (double v : c.epe) top = std::max(top, v);
  for (double v : c.oracle) top = std::max(top, v);
  top = top > 0 ? top : 1;
  auto path = [&](const std::vector<double>& y) {
    std::string d;
    for (size_t i = 0; i < c.fractions.size(); ++i) {
      const double px = pad + (1 - c.fractions[i]) * (w - 2 * pad);
      const double py = h - pad - y[i] / top * (h - 2 * pad);
      d += fmt::format("{}{:.1f},{:.1f}", i ? " L" : "M", px, py);
    }
    return d;
  };
  return fmt::format(
      "<svg class=\"curve\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">"
      "<rect x=\"{2}\" y=\"{2}\" width=\"{3}\" height=\"{4}\" fill=\"none\" stroke=\"#999\"/>"
      "<path d=\"{5}\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"2\"/>"
      "<path d=\"{6}\" fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" "
      "stroke-dasharray=\"5,3\"/>"
      "<text x=\"{2}\" y=\"{7}\" font-size=\"11\">pixels removed, most uncertain first: 0 % "
      "&#8594; {8:.0f} %</text>"
      "<text x=\"4\" y=\"{9}\" font-size=\"11\">EPE {10:.2f} px</text>"
      "<text x=\"{11}\" y=\"{9}\" font-size=\"11\" fill=\"#d62728\">{12} (area {13:.3f})</text>"
      "<text x=\"{11}\" y=\"{14}\" font-size=\"11\" fill=\"#1f77b4\">oracle (area {15:.3f})</text>"
      "</svg>",
      w, h, pad, w - 2 * pad, h - 2 * pad, path(c.epe), path(c.oracle), h - 8,
      100 * (1 - c.fractions.front()), pad - 6, top, w / 2, escape(m.name), c.area, pad + 8,
      c.oracle_area);
}

}  // namespace

std::string png_data_uri(const cv::Mat& rgb, int max_width) {
  if (rgb.empty()) throw Error("report: an empty image");
  cv::Mat eight;
  if (rgb.depth() == CV_8U) {
    eight = rgb;
  } else {
    rgb.convertTo(eight, CV_8U, 255.0);
  }
  if (max_width > 0 && eight.cols > max_width) {
    cv::resize(eight, eight, cv::Size(max_width, std::max(1, eight.rows * max_width / eight.cols)),
               0, 0, cv::INTER_AREA);
  }
  cv::Mat bgr = eight;
  if (eight.channels() == 3) cv::cvtColor(eight, bgr, cv::COLOR_RGB2BGR);
  return "data:image/png;base64," + base64(encode_image(bgr, ".png", "report"));
}

std::string html_report(const std::vector<ReportMethod>& methods, std::vector<ReportImage> images,
                        const ReportOptions& o) {
  std::stable_sort(images.begin(), images.end(), [](const ReportImage& a, const ReportImage& b) {
    const double ea = a.methods.empty() ? 0 : a.methods[0].metrics.epe;
    const double eb = b.methods.empty() ? 0 : b.methods[0].metrics.epe;
    return ea > eb;
  });
  const std::string header =
      "<tr><th>method</th><th>EPE px</th><th>D1 %</th><th>bad-2 %</th><th>px-1 %</th>"
      "<th>pixels</th></tr>";
  std::string page = fmt::format(
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title><style>"
      "body{{font-family:sans-serif;margin:16px}}table{{border-collapse:collapse}}"
      "td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}"
      "td:first-child,th:first-child{{text-align:left}}figure{{display:inline-block;margin:4px}}"
      "figcaption{{font-size:12px}}.image{{border-top:1px solid #aaa;margin-top:12px}}"
      "</style></head><body>\n<h1>{0}</h1>\n<h2>Mean over {1} image{3}</h2>\n"
      "<table id=\"summary\">{2}",
      escape(o.title), images.size(), header, images.size() == 1 ? "" : "s");
  for (const ReportMethod& m : methods) {
    page +=
        "<tr class=\"method\"><td>" + escape(m.name) + "</td>" + metrics_cells(m.mean) + "</tr>";
  }
  page += "</table>\n";
  bool curves = false;
  for (const ReportMethod& m : methods) {
    if (m.sparsification.fractions.empty()) continue;
    if (!curves) page += "<h2>Sparsification: the confidence against the oracle</h2>\n";
    curves = true;
    page += sparsification_svg(m) + "\n";
  }
  page += "<h2>Per image, worst first (by " +
          escape(methods.empty() ? std::string("EPE") : methods[0].name + "'s EPE") + ")</h2>\n";
  for (const ReportImage& im : images) {
    page += "<div class=\"image\" id=\"" + escape(im.id) + "\"><h3>" + escape(im.id) + "</h3>";
    page += "<table>" + header;
    for (const ReportMethodImage& m : im.methods) {
      page += "<tr><td>" + escape(m.method) + "</td>" + metrics_cells(m.metrics) + "</tr>";
    }
    page += "</table>\n<div><figure><img src=\"" + png_data_uri(im.left, o.max_width) +
            "\" alt=\"left\"><figcaption>Left view</figcaption></figure></div>\n";
    for (const ReportMethodImage& m : im.methods) {  // one row a method
      page += "<div>";
      for (const auto& [image, what] :
           {std::pair{&m.disparity, "disparity"}, std::pair{&m.error, "error"}}) {
        page += "<figure><img src=\"" + png_data_uri(*image, o.max_width) + "\" alt=\"" +
                escape(m.method) + " " + what + "\"><figcaption>" + escape(m.method) + ": " + what +
                "</figcaption></figure>";
      }
      page += "</div>\n";
    }
    page += "</div>\n";
  }
  // Once loaded, the page counts its images that decoded and those that did not (a browser's
  // check that none is broken: tests/scripts/report_in_browser.sh).
  page +=
      "<script>window.addEventListener('load', () => { const i = [...document.images]; "
      "document.body.dataset.loadedImages = i.filter(x => x.naturalWidth > 0).length; "
      "document.body.dataset.brokenImages = i.filter(x => x.naturalWidth == 0).length; });"
      "</script>\n";
  return page + "</body></html>\n";
}

}  // namespace tristereo
