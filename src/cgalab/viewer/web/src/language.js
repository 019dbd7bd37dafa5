// CLUScript highlighting for CodeMirror 6: a stream tokenizer (comments, strings, numbers, keywords, built-ins).
import { StreamLanguage } from "@codemirror/language";
import names from "./names.json";

const KEYWORDS = new Set(["if", "else", "loop", "break"]);
// The built-in names, generated from cgalab.clu.builtins's tables by the Makefile (python -m cgalab.viewer.names):
// the functions, the constants (every colour with its M and D shades), the modes and the interpreter's variables.
const BUILTINS = new Set([...names.functions, ...names.constants, ...names.modes, ...names.variables]);

export const cluscript = StreamLanguage.define({
  name: "cluscript",
  startState: () => ({ inComment: false }),
  token(stream, state) {
    if (state.inComment) {
      if (stream.skipTo("*/")) { stream.next(); stream.next(); state.inComment = false; } else stream.skipToEnd();
      return "comment";
    }
    if (stream.eatSpace()) return null;
    if (stream.match("//")) { stream.skipToEnd(); return "comment"; }
    if (stream.match("/*")) { state.inComment = true; return "comment"; }
    if (stream.match(/^"[^"]*"?/)) return "string";
    if (stream.match(/^(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?/)) return "number";
    if (stream.match(/^[A-Za-z_][A-Za-z0-9_]*/)) {
      const word = stream.current();
      if (KEYWORDS.has(word)) return "keyword";
      if (BUILTINS.has(word)) return "atom";
      return "variableName";
    }
    if (stream.match(/^[:?](?=\s*[A-Za-z_(*~!-])/) && stream.column() === stream.indentation()) return "meta";
    stream.next();
    return "operator";
  },
  languageData: { commentTokens: { line: "//", block: { open: "/*", close: "*/" } } },
});
