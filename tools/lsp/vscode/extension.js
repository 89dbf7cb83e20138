// The ILMR extension for VS Code: starts ilmr-lsp over stdio for .ilmr files
// through vscode-languageclient and passes the `ilmr.*` settings to it (robot
// model, skill folders). Highlighting is the TextMate grammar in syntaxes/.
'use strict';
const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

let client;

function settings() {
  const c = vscode.workspace.getConfiguration('ilmr');
  return { robot: c.get('robot', ''), skillFolders: c.get('skillFolders', []) };
}

async function activate(context) {
  const command = vscode.workspace.getConfiguration('ilmr').get('server.path', 'ilmr-lsp');
  const serverOptions = { command, args: ['--stdio'], transport: TransportKind.stdio };
  const clientOptions = {
    documentSelector: [
      { scheme: 'file', language: 'ilmr' },
      { scheme: 'untitled', language: 'ilmr' },
    ],
    initializationOptions: settings(),
    synchronize: {
      configurationSection: 'ilmr',
      fileEvents: vscode.workspace.createFileSystemWatcher('**/*.{ilmr,ini,INI}'),
    },
  };
  client = new LanguageClient('ilmr', 'ILMR', serverOptions, clientOptions);
  context.subscriptions.push(client);
  await client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
