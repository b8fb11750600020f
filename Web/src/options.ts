// Generated from Python/raf/options.json by `/usr/bin/python3 -m raf.options typescript`
// (run in Python/); do not edit: change the table. Testing/python/test_options.py checks it is current.

export const MIN_BINS = 1;
export const MAX_BINS = 256;
export const MIN_IMAGE_SIDE = 1;
export const MAX_IMAGE_SIDE = 16384;
export const MAX_OUTPUT_BYTES = 8589934592;
export const MIN_DEPTH_LAYERS = 1;
export const MAX_DEPTH_LAYERS = 64;
export const MAX_STORE_SIDE = 65536;
export const MAX_STORE_VALUES = 2147483648;
export const MAX_JSON_BYTES = 16777216;
export const MAX_JSON_DEPTH = 64;
export const ENCODINGS = ["float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light", "png-depth"] as const;
export type Encoding = (typeof ENCODINGS)[number];
export const DEFAULT_ENCODING: Encoding = "png-depth";
export const KEYS = {
  "mode": {"type": "choice", "choices": ["catalyst", "native"], "default": "native"},
  "script": {"type": "path", "default": null},
  "channel": {"type": "string", "default": "input"},
  "array": {"type": "string", "default": null},
  "component": {"type": "int", "min": 0, "default": 0},
  "bins": {"type": "int", "min": 1, "max": 256, "default": 16},
  "size": {"type": "ints", "min": 1, "max": 16384, "default": [512, 512]},
  "range": {"type": "numbers", "default": null},
  "cameras": {"type": "cameras", "default": null},
  "views": {"type": "int", "min": 1, "max": 100000, "default": 1},
  "azimuth": {"type": "number", "default": 0.0},
  "elevation": {"type": "number", "default": 0.0},
  "zoom": {"type": "number", "min": 0, "default": 1.0},
  "parallel": {"type": "bool", "default": false},
  "opacity": {"type": "opacity", "default": null},
  "sample_distance": {"type": "number", "min": 0, "default": 0.0},
  "unit_distance": {"type": "number", "min": 0, "default": 1.0},
  "channels": {"type": "choice_list", "choices": ["depth_moment", "optical_depth", "optical_depth_moments"], "default": []},
  "depth_layers": {"type": "int", "min": 1, "max": 64, "default": 1},
  "encoding": {"type": "choice", "choices": ["float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light", "png-depth"], "default": "png-depth"},
  "encoding_params": {"type": "object", "default": null},
  "encoding_param": {"type": "key_value", "default": []},
  "output": {"type": "path", "default": "insitu.raf"},
  "overwrite": {"type": "bool", "default": false},
  "append": {"type": "bool", "default": false},
  "frequency": {"type": "int", "min": 1, "default": 1},
  "start": {"type": "int", "min": 0, "default": 0},
  "threads": {"type": "int", "min": 0, "max": 4096, "default": 0},
  "compositing": {"type": "choice", "choices": ["2-3 swap", "direct send", "gather"], "default": "2-3 swap"},
  "boundary_exchange": {"type": "choice", "choices": ["automatic", "off", "on"], "default": "automatic"},
  "separate_phases": {"type": "bool", "default": false},
  "report": {"type": "bool", "default": true},
  "pieces_as_given": {"type": "bool", "default": true},
  "sampling_dimensions": {"type": "ints", "min": 0, "max": 4096, "default": [0, 0, 0]},
  "dims": {"type": "ints", "min": 2, "default": null},
  "dtype": {"type": "choice", "choices": ["float32", "float64", "int16", "int32", "int8", "uint16", "uint32", "uint8"], "default": null},
  "spacing": {"type": "numbers", "min": 0, "default": [1.0, 1.0, 1.0]},
  "origin": {"type": "numbers", "default": [0.0, 0.0, 0.0]},
  "cell_to_point": {"type": "bool", "default": false},
  "camera": {"type": "path", "default": null},
  "tf_range": {"type": "choice", "choices": ["bins", "preset"], "default": "bins"},
  "ground_truth": {"type": "path", "default": null},
  "ground_truth_per_bin": {"type": "bool", "default": false},
  "ground_truth_opacity_scale": {"type": "string", "default": null},
  "background": {"type": "numbers", "min": 0, "max": 1, "default": [0.0, 0.0, 0.0]},
  "time_step": {"type": "string", "default": "0"},
  "max_samples_per_ray": {"type": "number", "min": 1, "default": 1000000.0},
  "max_store_size": {"type": "string", "default": "2G"},
} as const;
