// The extension's entry point: starts `maherp lsp` as the language server for .task files.
'use strict';
const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

let client;

// The server command from the settings: maherp.path, with the consistency options as flags.
function serverOptions() {
  const cfg = vscode.workspace.getConfiguration('maherp');
  const args = ['lsp', '--max-nodes', String(cfg.get('maxNodes', 200000))];
  if (!cfg.get('consistency', true)) args.push('--no-consistency');
  // With the stdio transport the client adds --stdio, which `maherp lsp` accepts.
  return { command: cfg.get('path', 'maherp'), args, transport: TransportKind.stdio };
}

async function start() {
  client = new LanguageClient('maherp', 'maherp task language server', serverOptions(), {
    documentSelector: [
      { scheme: 'file', language: 'task' },
      { scheme: 'untitled', language: 'task' },
    ],
  });
  try {
    await client.start();
  } catch (err) {
    vscode.window.showErrorMessage(
      `Could not start '${vscode.workspace.getConfiguration('maherp').get('path')} lsp': ${err.message}. ` +
        'Set maherp.path to the maherp executable.');
  }
}

async function restart() {
  if (client) await client.stop().catch(() => {});
  await start();
}

function activate(context) {
  context.subscriptions.push(vscode.commands.registerCommand('maherp.restartServer', restart));
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration((e) => {
      if (e.affectsConfiguration('maherp.path') || e.affectsConfiguration('maherp.maxNodes') ||
          e.affectsConfiguration('maherp.consistency')) {
        restart();
      }
    }));
  return start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
