// The report as a document: headings, paragraphs, lists, tables and figures,
// rendered twice from the one description, as a self-contained HTML page and
// as Markdown, so that index.html and README.md say the same thing. Every
// piece of text is plain text; the renderers escape it (results carry names
// and paths that must not become markup).
#pragma once

#include <string>
#include <vector>

namespace modalbench::report {

/// A table cell: its text and how it reads (a class of the HTML page).
struct Cell {
  std::string text;
  /// kBest: the best of its column, in bold (a number).
  enum class Tone { kPlain, kNumber, kGood, kBad, kNote, kBest } tone = Tone::kPlain;

  Cell() = default;
  Cell(std::string t, Tone k = Tone::kPlain) : text(std::move(t)), tone(k) {}  // NOLINT
  Cell(const char* t) : text(t) {}                                             // NOLINT
};

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<Cell>> rows;
};

/// A figure: a PNG beside the page, with the files it is drawn from.
struct FigureRef {
  std::string image;  ///< relative to the report folder: "figures/modes.png"
  std::string title;  ///< one line, also the image's alt text
  std::string caption;
  std::vector<std::string> sources;  ///< data and script files, relative
};

struct Block {
  enum class Kind {
    kHeading,
    kParagraph,
    kList,
    kTable,
    kFigure,
    kPreformatted,
    kFoldBegin,  ///< the start of reference material shown on request; `text` says what it is
    kFoldEnd
  } kind = Kind::kParagraph;
  int level = 2;                   ///< heading level
  std::string text;                ///< heading, paragraph or preformatted; a table's caption
  std::string link_label, link;    ///< a paragraph's closing link, if any (relative)
  std::string anchor;              ///< heading id
  std::vector<std::string> items;  ///< list items
  Table table;
  FigureRef figure;
};

class Document {
 public:
  explicit Document(std::string title) : title_(std::move(title)) {}

  void heading(int level, std::string text, std::string anchor);
  void paragraph(std::string text);
  /// A paragraph closed by a link to `href` (a file of the report) reading `label`.
  void paragraph(std::string text, std::string label, std::string href);
  /// Text kept as it is, in a fixed-width font: a sketch, equations.
  void preformatted(std::string text);
  void list(std::vector<std::string> items);
  void table(std::string caption, Table t);
  void figure(FigureRef f);
  /// The blocks until `unfold` are reference material: folded away on the
  /// page behind a line saying what they are (`summary`), so that the page
  /// reads in one pass; README.md folds them the same way.
  void fold(std::string summary);
  void unfold();
  /// Folds the blocks from index `first` (of blocks()) to the end.
  void fold_since(std::size_t first, std::string summary);

  const std::string& title() const { return title_; }
  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  std::string title_;
  std::vector<Block> blocks_;
};

/// The page: one HTML file with its style inline, no script and nothing
/// from the network; figures are <img> of files beside it.
std::string render_html(const Document& doc);

/// The same content as Markdown (GitHub's pipe tables, image links).
std::string render_markdown(const Document& doc);

/// Text made safe for HTML, as element content or a quoted attribute.
std::string escape_html(const std::string& text);

/// Text made safe for Markdown: every character that could start markup
/// (and '|' in tables) is backslash-escaped, and <, >, & are entities.
std::string escape_markdown(const std::string& text);

}  // namespace modalbench::report
