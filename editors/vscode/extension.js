// Starts `hexa lsp` for .ha files (vscode-languageclient over stdio). The binary and its extra
// arguments come from the settings `hexa.server.path` and `hexa.server.extraArgs`; a change of
// either restarts the server.
'use strict';

const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client;

function startClient() {
  const config = vscode.workspace.getConfiguration('hexa');
  const command = config.get('server.path', 'hexa');
  const args = ['lsp', ...config.get('server.extraArgs', [])];
  const server = { command, args };
  client = new LanguageClient(
    'hexa',
    'hexa language server',
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: 'file', language: 'hexa' },
        { scheme: 'untitled', language: 'hexa' },
      ],
    },
  );
  return client.start();
}

function activate(context) {
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration('hexa.server')) {
        if (client) {
          await client.stop();
        }
        await startClient();
      }
    }),
  );
  return startClient();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
