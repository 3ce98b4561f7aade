// The trace types baseplace's report draws, on plotly.js's core (which holds scatter): the one
// list of them. Add a trace type here when the report starts to use one; the browser test fails
// on a page that draws a type not registered.
var Plotly = require('plotly.js/lib/core');

Plotly.register([
    require('plotly.js/lib/heatmap'),
    require('plotly.js/lib/scatter3d'),
    require('plotly.js/lib/mesh3d'),
]);

module.exports = Plotly;
