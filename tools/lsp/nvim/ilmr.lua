-- ILMR in Neovim: the `ilmr` filetype for *.ilmr files, `//` comments, and
-- ilmr-lsp started for every ILMR buffer (one server per workspace root).
-- Works on Neovim 0.7 (vim.lsp.start_client) and 0.8+ (vim.lsp.start).
--
-- In init.lua:
--   vim.g.ilmr_lsp = { cmd = { 'ilmr-lsp' }, robot = 'moro', skill_folders = { 'skills' } }
--   dofile('/path/to/ilmr/tools/lsp/nvim/ilmr.lua')
-- Every key of vim.g.ilmr_lsp is optional; `cmd` defaults to $ILMR_LSP, else
-- `ilmr-lsp` on PATH. See docs/EDITORS.md.
local M = {}
M.clients = {}

local function options()
  return vim.g.ilmr_lsp or {}
end

-- The workspace root: the nearest folder above the file holding .git or
-- stdlib_skills/, else the file's own folder.
local function root_of(path)
  local dir = vim.fn.fnamemodify(path, ':p:h')
  local d = dir
  while d ~= '/' and d ~= '' do
    if vim.fn.isdirectory(d .. '/.git') == 1 or vim.fn.isdirectory(d .. '/stdlib_skills') == 1 then
      return d
    end
    d = vim.fn.fnamemodify(d, ':h')
  end
  return dir
end

function M.config(bufnr)
  local o = options()
  local cmd = o.cmd or { os.getenv('ILMR_LSP') or 'ilmr-lsp' }
  local init = { robot = o.robot, skillFolders = o.skill_folders }
  if next(init) == nil then init = vim.empty_dict() end
  return {
    name = 'ilmr-lsp',
    cmd = cmd,
    root_dir = root_of(vim.api.nvim_buf_get_name(bufnr)),
    init_options = init,
  }
end

function M.start(bufnr)
  local config = M.config(bufnr)
  if vim.lsp.start then
    return vim.lsp.start(config, { bufnr = bufnr })
  end
  local id = M.clients[config.root_dir]
  if not id or vim.lsp.get_client_by_id(id) == nil then
    id = vim.lsp.start_client(config)
    M.clients[config.root_dir] = id
  end
  if id then vim.lsp.buf_attach_client(bufnr, id) end
  return id
end

local group = vim.api.nvim_create_augroup('ilmr', { clear = true })
vim.api.nvim_create_autocmd({ 'BufRead', 'BufNewFile' }, {
  group = group,
  pattern = '*.ilmr',
  callback = function(args) vim.bo[args.buf].filetype = 'ilmr' end,
})
vim.api.nvim_create_autocmd('FileType', {
  group = group,
  pattern = 'ilmr',
  callback = function(args)
    vim.bo[args.buf].commentstring = '// %s'
    M.start(args.buf)
  end,
})

return M
