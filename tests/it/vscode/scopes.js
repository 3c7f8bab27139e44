// The scopes the TextMate grammar gives each piece of a `.ha` text, as an editor applies it:
// at each position the rule whose match starts first wins (on a tie the earlier rule), a rule's
// `captures` name its groups, `include`s and `patterns` are expanded in order, and a
// `begin`/`end` rule spans to its end. The regexes are run by JavaScript's engine, which reads
// the grammar's (look-behind, `\b`, classes) as Oniguruma does.
//
// usage: node scopes.js GRAMMAR.json FILE.ha  ->  one JSON line per piece: [line, text, scope]
'use strict';
const fs = require('fs');
const [grammarFile, textFile] = process.argv.slice(2);
const grammar = JSON.parse(fs.readFileSync(grammarFile, 'utf8'));

function rules(list) {
  const out = [];
  for (const r of list) {
    if (r.include) {
      out.push(...rules([grammar.repository[r.include.slice(1)]]));
    } else if (r.patterns && !r.match && !r.begin) {
      out.push(...rules(r.patterns));
    } else {
      out.push(r);
    }
  }
  return out;
}

const top = rules(grammar.patterns).map((r) => ({
  rule: r,
  re: new RegExp(r.match || r.begin, 'dg'),
  end: r.end ? new RegExp(r.end, 'dg') : null,
}));

const lines = fs.readFileSync(textFile, 'utf8').split('\n');
lines.forEach((line, n) => {
  let pos = 0;
  while (pos < line.length) {
    let best = null;
    for (const r of top) {
      r.re.lastIndex = pos;
      const m = r.re.exec(line);
      if (m && m[0].length > 0 && (!best || m.index < best.m.index)) {
        best = { r, m };
      }
    }
    if (!best) break;
    const { r, m } = best;
    let end = m.index + m[0].length;
    if (r.end) {
      r.end.lastIndex = end;
      const e = r.end.exec(line);
      end = e ? e.index + e[0].length : line.length;
      console.log(JSON.stringify([n, line.slice(m.index, end), r.rule.name]));
    } else if (r.rule.captures) {
      for (const [g, c] of Object.entries(r.rule.captures)) {
        const at = m.indices[Number(g)];
        if (at && c.name) {
          console.log(JSON.stringify([n, line.slice(at[0], at[1]), c.name]));
        }
      }
    } else {
      console.log(JSON.stringify([n, m[0], r.rule.name]));
    }
    pos = end;
  }
});
