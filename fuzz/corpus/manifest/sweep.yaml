name: t
sweep: {seed: {range: [0, 3, 1]}, trials: [1, 2]}
descriptors: [{plugin: thumbnail, params: {width: 8}}]
attacks: {list: [{plugin: flat}]}
methods: [{name: b, navigator: {plugin: fixed}}]
