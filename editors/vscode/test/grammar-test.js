// Tokenises every bundled task and parse corpus file with the extension's TextMate grammar through
// vscode-textmate and vscode-oniguruma (VS Code's own engine), then checks two things:
//  1. per-word invariants from an independent scan of the text: every keyword, relation name,
//     number, unit after a number and comment gets the scope the language gives it;
//  2. the full token/scope listing equals the reviewed file test/expected/<dir>/<name>.scopes
//     (rewrite them with --update and review the diff; under CI, CI=true, --update is refused).
// usage: node test/grammar-test.js SOURCE_DIR [--update]
'use strict';
const update = process.argv.includes('--update');
if (update && process.env.CI === 'true') {
  console.error('grammar test: --update while CI=true: CI compares with the expected listings, it never rewrites them');
  process.exit(1);
}
const fs = require('fs');
const path = require('path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const sourceDir = path.resolve(process.argv[2] || path.join(__dirname, '..', '..', '..'));
const here = path.join(__dirname, '..');

async function registry() {
  const wasm = fs.readFileSync(require.resolve('vscode-oniguruma/release/onig.wasm')).buffer;
  await oniguruma.loadWASM(wasm);
  return new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (p) => new oniguruma.OnigScanner(p),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scope) => {
      if (scope !== 'source.task') return null;
      const file = path.join(here, 'syntaxes', 'task.tmLanguage.json');
      return vsctm.parseRawGrammar(fs.readFileSync(file, 'utf8'), file);
    },
  });
}

// Tokens per line: [{line, start, end, text, scopes}], the grammar's root scope left out.
function tokenise(grammar, text) {
  const out = [];
  let state = vsctm.INITIAL;
  text.split(/\r\n|\r|\n/).forEach((line, i) => {
    const r = grammar.tokenizeLine(line, state);
    for (const t of r.tokens) {
      const s = line.substring(t.startIndex, t.endIndex);
      if (/^\s*$/.test(s)) continue;
      out.push({ line: i, start: t.startIndex, end: t.endIndex, text: s, scopes: t.scopes.slice(1) });
    }
    state = r.ruleStack;
  });
  return out;
}

const KEYWORDS = new Set(('task sampling streams observation relation level label composite composition admissible ' +
  'transitions predictors motion classifier for on duration within confidence initial same other stream window ' +
  'horizon end').split(' '));
const RELATIONS = new Set(('before meets overlaps starts during finishes equals after met_by overlapped_by started_by ' +
  'contains finished_by any').split(' '));
const UNITS = new Set(['s', 'ms', 'samples', 'Hz']);

// An independent scan: comments, strings, words and numbers with their positions.
function scan(text) {
  const items = [];
  const lines = text.split(/\r\n|\r|\n/);
  let inBlock = false;
  lines.forEach((line, li) => {
    let i = 0;
    let prev = null;  // the previous word or number item on the line
    while (i < line.length) {
      if (inBlock) {
        const e = line.indexOf('*/', i);
        const end = e < 0 ? line.length : e + 2;
        items.push({ kind: 'comment', line: li, start: i, end });
        if (e >= 0) inBlock = false;
        i = end;
        continue;
      }
      const c = line[i];
      if (line.startsWith('//', i)) {
        items.push({ kind: 'comment', line: li, start: i, end: line.length });
        break;
      }
      if (line.startsWith('/*', i)) {
        inBlock = true;
        items.push({ kind: 'comment', line: li, start: i, end: i + 2 });
        i += 2;
        continue;
      }
      if (c === '"') {
        let j = i + 1;
        while (j < line.length && line[j] !== '"') j += line[j] === '\\' ? 2 : 1;
        i = Math.min(j + 1, line.length);
        prev = null;
        continue;
      }
      let m = /^[A-Za-z_][A-Za-z0-9_]*/.exec(line.slice(i));
      if (m) {
        const it = { kind: 'word', text: m[0], line: li, start: i, end: i + m[0].length, afterNumber: prev && prev.kind === 'number' };
        items.push(it);
        prev = it;
        i += m[0].length;
        continue;
      }
      m = /^(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?/.exec(line.slice(i));
      if (m) {
        const it = { kind: 'number', line: li, start: i, end: i + m[0].length };
        items.push(it);
        prev = it;
        i += m[0].length;
        continue;
      }
      if (c !== ' ' && c !== '\t') prev = null;
      i += 1;
    }
  });
  return items;
}

function scopesAt(tokens, line, col) {
  const t = tokens.find((x) => x.line === line && x.start <= col && col < x.end);
  return t ? t.scopes.join(' ') : '';
}

function invariants(file, text, tokens, problems) {
  for (const it of scan(text)) {
    const s = scopesAt(tokens, it.line, it.start);
    const where = `${file}:${it.line + 1}:${it.start + 1}`;
    const expect = (cond, what) => { if (!cond) problems.push(`${where}: ${what}, got '${s}'`); };
    if (it.kind === 'comment') expect(s.includes('comment.'), 'comment');
    else if (it.kind === 'number') expect(s.includes('constant.numeric'), 'number');
    else if (it.afterNumber && UNITS.has(it.text)) expect(s.includes('keyword.other.unit'), `unit '${it.text}'`);
    else if (RELATIONS.has(it.text)) expect(s.includes('support.constant.relation'), `relation '${it.text}'`);
    else if (KEYWORDS.has(it.text)) expect(/keyword\.|constant\.language\.end/.test(s), `keyword '${it.text}'`);
    else expect(/entity\.name|variable\.|support\.function|keyword\.other|constant\.language/.test(s), `name '${it.text}'`);
  }
}

// A very long token stream (the deep-nesting corpus files) is summarised: its token count per scope.
function listing(tokens) {
  if (tokens.length > 4000) {
    const counts = new Map();
    for (const t of tokens) counts.set(t.scopes.join(' '), (counts.get(t.scopes.join(' ')) || 0) + 1);
    return `${tokens.length} tokens\n` + [...counts.entries()].sort().map(([k, n]) => `${n} ${k}`).join('\n') + '\n';
  }
  return tokens.map((t) => `${t.line + 1}:${t.start + 1} ${JSON.stringify(t.text)} ${t.scopes.join(' ')}`).join('\n') + '\n';
}

async function main() {
  const grammar = await (await registry()).loadGrammar('source.task');
  const sets = [
    { dir: 'tasks', invariants: true },
    { dir: 'tests/parse/pass', invariants: true },
    { dir: 'tests/parse/fail', invariants: false },  // broken on purpose: only the reviewed listing
    { dir: 'tests/lsp', invariants: true },
  ];
  const problems = [];
  let files = 0;
  for (const set of sets) {
    const dir = path.join(sourceDir, set.dir);
    for (const name of fs.readdirSync(dir).filter((n) => n.endsWith('.task')).sort()) {
      const text = fs.readFileSync(path.join(dir, name), 'utf8');
      const tokens = tokenise(grammar, text);
      // reserved_names.task puts reserved words in name positions on purpose: scoped by position.
      if (set.invariants && name !== 'reserved_names.task') invariants(`${set.dir}/${name}`, text, tokens, problems);
      const expectedFile = path.join(here, 'test', 'expected', set.dir.replace(/\//g, '_'), name + '.scopes');
      const got = listing(tokens);
      if (update) {
        fs.mkdirSync(path.dirname(expectedFile), { recursive: true });
        fs.writeFileSync(expectedFile, got);
      } else if (!fs.existsSync(expectedFile)) {
        problems.push(`${set.dir}/${name}: no expected listing ${path.relative(here, expectedFile)}`);
      } else if (fs.readFileSync(expectedFile, 'utf8') !== got) {
        const want = fs.readFileSync(expectedFile, 'utf8').split('\n');
        const have = got.split('\n');
        const k = want.findIndex((l, i) => l !== have[i]);
        problems.push(`${set.dir}/${name}: listing differs at entry ${k + 1}:\n  expected ${want[k]}\n  got      ${have[k]}`);
      }
      files += 1;
    }
  }
  for (const p of problems) console.error(p);
  console.log(`grammar test: ${files} files, ${problems.length} problems${update ? ' (listings rewritten)' : ''}`);
  process.exit(problems.length ? 1 : 0);
}

main().catch((e) => { console.error(e); process.exit(1); });
