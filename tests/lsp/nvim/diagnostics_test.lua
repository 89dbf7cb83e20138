-- Neovim headless as an LSP client of ilmr-lsp (ctest lsp_nvim): the shipped
-- configuration (tools/lsp/nvim/ilmr.lua) starts the server for a task with
-- non-ASCII text, Neovim's own LSP client (UTF-16 positions) receives the
-- diagnostics, and the test checks their messages, ids and byte columns,
-- which Neovim converts from the server's UTF-16 ones. Prints
-- "lsp_nvim: ok" and quits; any failure quits with status 1.
local function fail(msg)
  io.stdout:write('lsp_nvim: FAIL ' .. msg .. '\n')
  vim.cmd('cquit 1')
end

local ok, err = pcall(function()
  dofile(assert(os.getenv('ILMR_NVIM_CONFIG'), 'ILMR_NVIM_CONFIG unset'))
  local dir = vim.fn.tempname()
  vim.fn.mkdir(dir, 'p')
  local path = dir .. '/task.ilmr'
  -- Line 2: the raw text of break() holds a 4-byte emoji (2 UTF-16 units),
  -- so the trailing `x` is at UTF-16 column 10 but byte column 12; the
  -- server sends 10 and Neovim's byte column is 12 only if that was UTF-16.
  vim.fn.writefile({ '// Größe: 🤖', 'break(🤖) x', 'speed(1.5)' }, path)
  vim.cmd('edit ' .. path)
  if vim.bo.filetype ~= 'ilmr' then fail('filetype is ' .. vim.bo.filetype) end
  local got = vim.wait(20000, function() return #vim.diagnostic.get(0) >= 3 end, 50)
  if not got then fail('no diagnostics within 20 s') end
  local diags = vim.diagnostic.get(0)
  local function code(d) return d.code or (d.user_data and d.user_data.lsp and d.user_data.lsp.code) end
  local by = {}
  for _, d in ipairs(diags) do by[code(d)] = d end
  local d1, d2 = by.ParseTrailingTokens, by.CheckSpeedAboveMax
  if not d1 or not d2 then fail('diagnostics: ' .. vim.inspect(diags)) end
  if d1.lnum ~= 1 or d1.col ~= 12 or d1.end_col ~= 13 then
    fail(string.format('trailing-token diagnostic at %d:%d-%d, want 1:12-13', d1.lnum, d1.col, d1.end_col))
  end
  if d2.lnum ~= 2 or d2.col ~= 6 then
    fail(string.format('speed diagnostic at %d:%d code %s', d2.lnum, d2.col, tostring(code(d2))))
  end
  if not d2.message:find("beyond the maximum ±0.8 m/s of moro", 1, true) then fail('message ' .. d2.message) end
  if d2.severity ~= vim.diagnostic.severity.ERROR then fail('severity ' .. d2.severity) end
  io.stdout:write('lsp_nvim: ok (' .. #diags .. ' diagnostics; ' .. d1.message .. ')\n')
  for _, c in pairs(vim.lsp.get_active_clients()) do c.stop() end
  vim.wait(2000, function() return #vim.lsp.get_active_clients() == 0 end, 50)
end)
if not ok then fail(tostring(err)) end
vim.cmd('qall!')
